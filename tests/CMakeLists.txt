# Cross-module integration tests. Unit tests live beside the code they test.
