#!/usr/bin/env bash
# LQG synthesis time (linearization at the design point, LQR and Kalman CAREs through SLICOT)
# against Octave's control package solving the same lqr + lqe on the same 6-state matrices, in the
# same run. Prints one JSON line. Usage: bench/lqg_synthesis.sh [BUILD_DIR]
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
ours=$("$build/bench/bench_plugin_update" --benchmark_filter=LqgSynthesis --benchmark_format=json 2>/dev/null |
       python3 -c 'import json,sys; b=json.load(sys.stdin)["benchmarks"][0]; print(b["real_time"] * {"us":1e-6,"ns":1e-9,"ms":1e-3}[b["time_unit"]])')
octave_s=$(octave --no-gui --quiet --eval '
pkg load control
A = zeros(6); A(1,3) = 1; A(2,4) = 1; A(3,3) = -0.097579; A(3,5) = 1.150094; A(4,2) = -1.499746; A(4,4) = -0.08645;
A(4,6) = 2.745409; A(5,5) = -2.602811; A(6,6) = -0.698324; B = zeros(6,2); B(6,1) = 0.698324; B(5,2) = 2.602811;
C = [eye(2) zeros(2,4)]; n = 200; tic;
for k = 1:n, K = lqr(A, B, diag([100 5 1 1 1 1]), eye(2)); L = lqe(A, eye(6), C, eye(6), eye(2)); end
printf("%.9g\n", toc / n);' 2>/dev/null | head -1)
python3 -c "import json; o=$octave_s; r=$ours; print(json.dumps({'rotorlab_synthesis_s': r, 'octave_lqr_lqe_s': o, 'rotorlab_over_octave': round(r/o, 4)}))"
