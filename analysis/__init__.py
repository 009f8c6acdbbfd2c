"""The batch that regenerates the paper: parameter profiles, the papermill driver, benchmarks."""
