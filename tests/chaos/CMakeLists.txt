# Kill and disk-full tests (issue 21; scripts/chaos.sh, docs/reliability.md), at CI size: a collection of
# 3 episodes killed at 3 random moments, then filling a tmpfs at 10 %, 50 % and 90 % of its bytes.
# The full campaigns (collect, a checkpointed fit, paper --preset tiny; 20 kills each) are
# scripts/chaos.sh's defaults. Without the right to mount a tmpfs the disk-full test exits 77,
# which ctest reports as skipped.
add_test(NAME chaos.kill_collect
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/chaos.sh --build ${PROJECT_BINARY_DIR} --jobs collect-small --kills 3 --seed 7)
add_test(NAME chaos.diskfull_collect
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/chaos.sh --mode diskfull --build ${PROJECT_BINARY_DIR} --jobs collect-small)
fdb_timeout(chaos_timeout 600)
set_tests_properties(chaos.kill_collect chaos.diskfull_collect PROPERTIES TIMEOUT ${chaos_timeout} RUN_SERIAL FALSE)
set_tests_properties(chaos.diskfull_collect PROPERTIES SKIP_RETURN_CODE 77)
