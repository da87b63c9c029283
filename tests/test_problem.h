/* SPDX-License-Identifier: MIT */
/* The former home of load(), now in tests/test_util.h with the other
   helpers the C tests share; include that.  Kept so that a test written
   against this name still builds. */
#include "test_util.h"
