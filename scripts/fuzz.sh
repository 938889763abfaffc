#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang-14, ASan + UBSan + fuzzer) and runs each on a corpus
# seeded from ../shared/data (small files, heads of large ones) and tiny synthetic files written
# here; nothing is copied into the repository. Two stages per target:
#   1. replay: every seed run once (deterministic). A seed that crashes, trips a sanitizer or is
#      accepted wrongly is a failure: exit 3. The reduced inputs of past findings are cases of
#      tests/fuzz (the test suite), so they are replayed there.
#   2. explore: SECONDS (default 60) of libFuzzer's random mutation. Prints per target the
#      executions and the findings (crash-, leak-, timeout-, oom- files, listed with the command
#      that reproduces each in $BUILD_DIR/fuzz-runs/findings.txt). A finding here is a random
#      path: with FUZZ_FINDINGS=fail (the default) it exits 1; with FUZZ_FINDINGS=report (CI) it is
#      reported and the exit stays 0, so that a crash found by chance in code the change did not
#      touch does not block every landing. A target that cannot run at all still exits 1.
#
#   scripts/fuzz.sh [SECONDS]
# Environment: BUILD_DIR (build-fuzz; .ci/run shares build-asan with the sanitizer test suite),
# JOBS (targets run at once, and build jobs; default nproc), FUZZ_NICE (nice level, 0),
# FUZZ_TARGETS (regex on target names, all), FUZZ_SKIP_BUILD=1 (run an existing build),
# FUZZ_FINDINGS (fail | report).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
build_dir="$(realpath -m "${BUILD_DIR:-$root/build-fuzz}")"  # absolute: the runs cd into their folders
jobs="${JOBS:-$(nproc)}"
nice_level="${FUZZ_NICE:-0}"
findings_mode="${FUZZ_FINDINGS:-fail}"
case "$findings_mode" in fail | report) ;; *) echo "error: FUZZ_FINDINGS is fail or report, not '$findings_mode'" >&2; exit 2 ;; esac
data="$root/../shared/data"

# --- build ----------------------------------------------------------------------------------------
if [ "${FUZZ_SKIP_BUILD:-0}" != 1 ]; then
  if ! command -v clang++-14 >/dev/null; then
    echo "error: clang++-14 not found (scripts/setup.sh installs clang-14 and libclang-rt-14-dev)" >&2
    exit 2
  fi
  extra=()
  # A new build dir holds the fuzz targets only; an existing one (build-asan) keeps its settings.
  [ -f "$build_dir/CMakeCache.txt" ] ||
    extra=(-DSTRATA_BUILD_TESTS=OFF -DSTRATA_BUILD_EXAMPLES=OFF -DSTRATA_BUILD_BENCHMARKS=OFF)
  CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSTRATA_SANITIZE=ON -DSTRATA_FUZZ=ON "${extra[@]}" >/dev/null
  cmake --build "$build_dir" -j "$jobs" --target fuzzers >&2
fi
fuzz_bin="$build_dir/fuzz"

# --- seeds ----------------------------------------------------------------------------------------
seeds="$build_dir/fuzz-seeds"
rm -rf "$seeds"
seed() {  # seed TARGET NAME: stdin becomes one seed file
  mkdir -p "$seeds/$1"
  cat >"$seeds/$1/$2"
}
from_data() {  # from_data TARGET NAME FILE [LINES]: a shared-data file, or its first LINES lines
  [ -f "$data/$3" ] || return 0
  if [ -n "${4:-}" ]; then head -n "$4" "$data/$3" | seed "$1" "$2"; else seed "$1" "$2" <"$data/$3"; fi
}
ply_head() {  # ply_head FILE N: a binary PLY cut to its first N vertices (header count rewritten)
  local header_bytes stride
  header_bytes=$(grep -a -b -m1 '^end_header' "$1" | cut -d: -f1)
  header_bytes=$((header_bytes + 11))
  stride=$(head -c "$header_bytes" "$1" | grep -a -c '^property float')
  head -c "$header_bytes" "$1" | sed -E "s/^element vertex [0-9]+/element vertex $2/"
  { tail -c +"$((header_bytes + 1))" "$1" | head -c "$((4 * stride * $2))"; } || true  # tail: SIGPIPE
}

from_data fuzz_pose_graph toy.g2o gtsam_graphs/toyExample.g2o
from_data fuzz_pose_graph klaus3.g2o gtsam_graphs/Klaus3.g2o
from_data fuzz_pose_graph pose3example.g2o gtsam_graphs/pose3example.txt
from_data fuzz_pose_graph w100_head.graph gtsam_graphs/w100.graph 60
from_data fuzz_pose_graph sphere_head.graph gtsam_graphs/sphere2500.txt 30
from_data fuzz_pose_graph victoria_head.g2o gtsam_graphs/victoria_park.txt 40
printf 'VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0.1\nEDGE_SE2 0 1 1 0 0.1 1 0 0 1 0 1\nFIX 0\n' |
  seed fuzz_pose_graph se2.g2o
printf 'EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1\n' | seed fuzz_pose_graph se3.g2o
printf 'VERTEX2 0 0 0 0\nVERTEX2 1 1 0 0\nEDGE2 0 1 1 0 0 1 0 1 1 0 0\nEQUIV 0 1\n' | seed fuzz_pose_graph toro2.graph

from_data fuzz_bal dubrovnik-1-1.txt gtsam_graphs/dubrovnik-1-1-pre.txt
from_data fuzz_bal dubrovnik-3-7.txt gtsam_graphs/dubrovnik-3-7-pre.txt
printf '1 1 1\n0 0 1.5 -2.5\n0 0 0\n0 0 0\n1 500 0 0\n0.1 0.2 5\n' | seed fuzz_bal tiny.txt

from_data fuzz_euroc_imu imu_head.csv euroc_v1_01_micro/mav0/imu0/data.csv 40
printf '#timestamp [ns],w_x,w_y,w_z,a_x,a_y,a_z\n1000,0,0,0,0,0,9.81\n2000,0.1,0,0,0,0,9.8\n' |
  seed fuzz_euroc_imu tiny.csv
from_data fuzz_euroc_camera cam_head.csv euroc_v1_01_micro/mav0/cam0/data.csv 40
printf '#timestamp [ns],filename\n1000,1000.png\n2000,2000.png\n' | seed fuzz_euroc_camera tiny.csv
printf '#timestamp [ns],filename\n1600000000000000000,1600000000000000000.pcd\n1600000000100000000,1600000000100000000.pcd\n' |
  seed fuzz_euroc_lidar tiny.csv
from_data fuzz_ground_truth euroc_head.csv euroc_gt/V1_01_easy.csv 30
from_data fuzz_ground_truth openvins_head.csv euroc_v1_01_micro/groundtruth_V1_01_easy_openvins.csv 30
printf '1.0,0,0,0,1,0,0,0\n2.5,1,0,0,1,0,0,0\n' | seed fuzz_ground_truth plain8.csv
printf '1000,0,0,0,1,0,0,0,0.1,0,0\n2000,1,0,0,1,0,0,0,0.1,0,0\n' | seed fuzz_ground_truth plain11.csv

from_data fuzz_sensor_yaml imu0.yaml euroc_v1_01_micro/mav0/imu0/sensor.yaml
from_data fuzz_sensor_yaml cam0.yaml euroc_v1_01_micro/mav0/cam0/sensor.yaml
cat <<'EOF' | seed fuzz_sensor_yaml lidar0.yaml
%YAML:1.0
sensor_type: lidar
T_BS:
  cols: 4
  rows: 4
  data: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.12, 0, 0, 0, 1]
rate_hz: 10
beam_elevations_deg: [-15, -13, -11, -9, -7, -5, -3, -1, 1, 3, 5, 7, 9, 11, 13, 15]
horizontal_resolution_deg: 0.2
min_range_m: 0.4
max_range_m: 100
range_noise_sigma_m: 0.03
EOF
seed fuzz_sim_config sim_default.yaml <"$root/frontends/datasets/config/sim_default.yaml"
printf 'imu:\n  rate_hz: 100\nlidar:\n  beams: 4\n  enabled: true\ncamera:\n  enabled: false\nrest_s: 1\n' |
  seed fuzz_sim_config tiny.yaml
seed fuzz_estimator_config vlio_default.yaml <"$root/frontends/fusion/config/vlio_default.yaml"
printf 'estimator:\n  window_states: 10\ngate:\n  condition_enter: 500\n' | seed fuzz_estimator_config tiny.yaml

cat <<'EOF' | seed fuzz_pcd ascii.pcd
# .PCD v0.7 - Point Cloud Data file format
VERSION 0.7
FIELDS x y z intensity t
SIZE 4 4 4 4 4
TYPE F F F F U
COUNT 1 1 1 1 1
WIDTH 3
HEIGHT 1
VIEWPOINT 0 0 0 1 0 0 0
POINTS 3
DATA ascii
1 2 3 10 0
4 5 6 20 50000
nan nan nan 0 90000
EOF
{
  printf 'VERSION 0.7\nFIELDS x y z time\nSIZE 4 4 4 8\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\n'
  printf 'VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n'
  # x y z (float32 1, 2, 3) and time (float64 0, then 0.05 s), little-endian.
  printf '\x00\x00\x80\x3f\x00\x00\x00\x40\x00\x00\x40\x40\x00\x00\x00\x00\x00\x00\x00\x00'
  printf '\x00\x00\x80\x3f\x00\x00\x00\x40\x00\x00\x40\x40\x9a\x99\x99\x99\x99\x99\xa9\x3f'
} | seed fuzz_pcd binary.pcd
if [ -f "$data/lidar_small_gicp/source.ply" ]; then ply_head "$data/lidar_small_gicp/source.ply" 64 | seed fuzz_ply source_head.ply; fi
cat <<'EOF' | seed fuzz_ply ascii.ply
ply
format ascii 1.0
element vertex 3
property float x
property float y
property float z
property double timestamp
end_header
1 2 3 1600000000.0
4 5 6 1600000000.05
7 8 9 1600000000.1
EOF
# KITTI .bin: float32 x y z intensity records.
printf '\x00\x00\x80\x3f\x00\x00\x00\x40\x00\x00\x40\x40\x00\x00\x00\x3f\x00\x00\x80\x40\x00\x00\xa0\x40\x00\x00\xc0\x40\x00\x00\x80\x3e' |
  seed fuzz_kitti_bin two_points.bin

printf '# t x y z qx qy qz qw\n1403715273.262142976 0.87 2.18 0.94 0 0 0 1\n1403715273.3121 0.88 2.18 0.94 0 0 0.0998 0.995\n' |
  seed fuzz_tum tiny.txt
printf '1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0.8 0 1 0 0.01 0 0 1 0.02\n' | seed fuzz_kitti_poses tiny.txt
from_data fuzz_eqvio_tracks eqvio_head.csv eqvio_v1_01_30s/eqvio_processed_30s.csv 150
{
  echo 'row_type,t_abs,t_rel,seq,frame_idx,landmark_id,gx,gy,gz,ax,ay,az,bgx,bgy,bgz,bax,bay,baz,u_norm,v_norm,key,value'
  for kv in camera_fx,458 camera_fy,457 camera_cx,367 camera_cy,248 T_ci_qw,1 T_ci_qx,0 T_ci_qy,0 T_ci_qz,0 \
    T_ci_tx,0.1 T_ci_ty,0 T_ci_tz,0 eqf.measurement_noise_variance_px,2; do
    echo "meta,,,,,,,,,,,,,,,,,,,,$kv"
  done
  echo 'vision_feature,1403715273.26,0,0,0,7,,,,,,,,,,,,,0.1,-0.2,,'
  echo 'vision_feature,1403715273.31,0.05,1,1,7,,,,,,,,,,,,,0.11,-0.2,,'
} | seed fuzz_eqvio_tracks tiny.csv

# --- run ------------------------------------------------------------------------------------------
mapfile -t targets < <(find "$fuzz_bin" -maxdepth 1 -name 'fuzz_*' -type f -perm -u+x -printf '%f\n' | sort |
  grep -E "${FUZZ_TARGETS:-.}")
[ ${#targets[@]} -gt 0 ] || { echo "error: no fuzz targets in $fuzz_bin" >&2; exit 2; }
out="$build_dir/fuzz-runs"
mkdir -p "$out"
# Each input at most 10 s (a hang is a finding) and 2 GiB per process.
limits=(-timeout=10 -rss_limit_mb=2048)

# 1. replay: libFuzzer given files (not folders) runs each once and stops at the first failure.
replay_failed=()
for t in "${targets[@]}"; do
  mkdir -p "$seeds/$t"
  mapfile -t files < <(find "$seeds/$t" -type f | sort)
  [ ${#files[@]} -gt 0 ] || continue
  if ! nice -n "$nice_level" "$fuzz_bin/$t" "${limits[@]}" "${files[@]}" >"$out/$t.replay.log" 2>&1; then
    replay_failed+=("$t")
  fi
done
if [ ${#replay_failed[@]} -gt 0 ]; then
  for t in "${replay_failed[@]}"; do
    echo "fuzz: $t fails on its seeds (log: $out/$t.replay.log):" >&2
    grep -m5 -E 'Running: |ERROR: |FINDING: |runtime error: |SUMMARY' "$out/$t.replay.log" | sed 's/^/  /' >&2 || true
  done
  exit 3
fi
echo "fuzz: ${#targets[@]} targets replayed their seeds cleanly" >&2

# 2. explore.
run_one() {
  local t="$1"
  mkdir -p "$out/$t/corpus" "$out/$t/findings"
  rm -f "$out/$t/findings/"*
  # -max_len 8192: the seeds are small, and what a reader does with bytes is found in short inputs.
  (cd "$out/$t" && nice -n "$nice_level" "$fuzz_bin/$t" -max_total_time="$seconds" -max_len=8192 "${limits[@]}" \
    -print_final_stats=1 -artifact_prefix="$out/$t/findings/" "$out/$t/corpus" "$seeds/$t" >"$out/$t/log" 2>&1) || true
}
for t in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  run_one "$t" &
done
wait

broken=0
n_findings=0
report="$out/findings.txt"
: >"$report"
printf '%-24s %12s %8s %9s  %s\n' target executions exec/s findings "corpus (log: $out/<target>/log)"
for t in "${targets[@]}"; do
  log="$out/$t/log"
  execs=$(grep -oE 'stat::number_of_executed_units: +[0-9]+' "$log" | tail -1 | grep -o '[0-9]*$' || true)
  rate=$(grep -oE 'stat::average_exec_per_sec: +[0-9]+' "$log" | tail -1 | grep -o '[0-9]*$' || true)
  n_find=$(find "$out/$t/findings" -type f | wc -l)
  n_corpus=$(find "$out/$t/corpus" -type f | wc -l)
  printf '%-24s %12s %8s %9s  %s\n' "$t" "${execs:-?}" "${rate:-?}" "$n_find" "$n_corpus"
  # No statistics and no finding: the target did not run (a finding's run stops before them).
  if [ -z "$execs" ] && [ "$n_find" -eq 0 ]; then
    broken=1
    echo "  $t did not run: $log" >&2
  fi
  if [ "$n_find" -gt 0 ]; then
    n_findings=$((n_findings + n_find))
    {
      echo "$t (log: $log)"
      grep -m3 -E 'ERROR: |FINDING: |runtime error: |SUMMARY' "$log" | sed 's/^/  /' || true
      find "$out/$t/findings" -type f -printf "  reproduce: $fuzz_bin/$t %p\n"
    } >>"$report"
  fi
done
if [ "$n_findings" -gt 0 ]; then
  sed 's/^/  /' "$report" >&2
  echo "fuzz: $n_findings new finding(s) in the ${seconds} s exploration, listed in $report;" \
    "fix each and keep its input as a case of tests/fuzz/test_fuzz_regressions.cpp" >&2
fi
[ "$broken" -eq 0 ] || exit 1
[ "$n_findings" -eq 0 ] || [ "$findings_mode" = report ] || exit 1
exit 0
