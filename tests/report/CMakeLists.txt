# tests for report/
