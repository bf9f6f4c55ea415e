# tests for app/
