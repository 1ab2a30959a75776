#!/usr/bin/env bash
# The whole test suite: core unit tests (GoogleTest, no ROS master) and rostest
# integration tests. Exits non-zero if anything fails to build or any test fails.
set -euo pipefail
source "$(dirname "$0")/env.sh"
bash "${DGF_REPO}/scripts/build.sh" tests
cd "${DGF_WS}"
rm -rf build/test_results
# catkin_make run_tests exits 0 even when tests fail; the verdict comes from
# catkin_test_results below. The GoogleTest binaries need no ROS master, so they run two
# at a time (test_core, the longest, first); the rostests run one at a time after them, as
# their nodes keep wall-clock deadlines (a tool pose older than 0.1 s is stale) that
# competing load breaks. The two groups are every test of `catkin_make run_tests`.
catkin_make run_tests_deformable_gf_gtest -j2 || true
catkin_make run_tests_deformable_gf_rostest -j1 || true
echo "================ test results ================"
catkin_test_results --verbose build/test_results > build/test_summary.txt 2>&1 && status=0 || status=$?
grep -E "FAILURE|ERROR" build/test_summary.txt || true
tail -n 1 build/test_summary.txt
# xunit files for the core and node tests (and the model-kind variants of cmake/model_kinds.cmake) must all be there: a test binary that
# crashed before writing results counts as a failure.
for name in gtest-test_core gtest-test_benchmarks gtest-test_realtime gtest-test_measured gtest-test_install rostest-test_ros_node rostest-test_ros_demo rostest-test_ros_tools rostest-test_ros_bag_replay rostest-test_ros_bad_start \
    rostest-test_ros_press_sweep rostest-test_ros_slide rostest-test_ros_fuzz rostest-test_ros_staleness \
    rostest-test_ros_moving_frame rostest-test_ros_record_contacts rostest-test_ros_lift_off gtest-test_measured_pipeline rostest-test_ros_record_probing \
    gtest-test_simulation gtest-test_multizone rostest-rostest_model_kinds \
    $(for t in slide lift_off fuzz press_sweep; do echo rostest-rostest_${t}_wavelet rostest-rostest_${t}_hierarchical; done); do
  if ! ls build/test_results/deformable_gf/${name}*.xml >/dev/null 2>&1; then
    echo "missing test results for ${name}"; status=1
  fi
done
python3 "${DGF_REPO}/scripts/count_test_results.py" build/test_results || status=1
exit ${status}
