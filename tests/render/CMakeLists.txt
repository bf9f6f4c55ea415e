# tests for render/
