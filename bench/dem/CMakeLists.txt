# DEM throughput benchmark
