/* Parameters of the synthetic test participants (tests/integration): section "test". They are
 * part of the registry so test scenarios pass the same whole-scenario check as real ones. */
#include "cfs_test_params.h"

static const cfs_param_def test_defs[] = {
    CFS_PARAM_D(cfs_test_params, gain, "test.gain", 0.5, (-1000, 1000),
                "feedback gain of the test chain"),
    CFS_PARAM_D(cfs_test_params, bias, "test.bias", 1.0, (-1e6, 1e6),
                "offset added by the test chain"),
    CFS_PARAM_I(cfs_test_params, hang_at_tick, "test.hang_at_tick", -1, (-1, 9223372036854775807.0),
                "the participant named test.hang_name stops progressing at this tick (-1: never)"),
    CFS_PARAM_S(cfs_test_params, hang_name, "test.hang_name", "", "participant that hangs"),
};

const cfs_param_table cfs_test_param_table = {
    "test", test_defs, sizeof test_defs / sizeof test_defs[0], sizeof(cfs_test_params)};
