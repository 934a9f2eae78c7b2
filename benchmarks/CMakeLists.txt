# Google Benchmark binaries. Each one's smallest case also runs under CTest as a smoke test
# (label benchmark-smoke); results with the commands that produced them: RESULTS.md.
find_package(benchmark REQUIRED)
