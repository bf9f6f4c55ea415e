# render speed benchmark
