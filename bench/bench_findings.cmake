# The net inspection's per-frame cost (issue 21: <= 3 ms per frame added to the onboard stack):
# the inspector, the findings mapper and both, on rendered sea-cage frames (sim::CameraRenderer,
# read-only use).
netpen_add_bench(bench_findings SOURCES bench_findings.cpp DEPS netpen::onboard netpen::sim netpen::io)
