// SPDX-License-Identifier: MIT
// Copyright (c) the smc_offboard authors. Our own code, not PX4's; see onboard/LICENSE.
//
// The portable core compiled as C++ (it is C99 and C++11 clean), so it takes PX4's C++ flags
// and needs no C flags of its own. The core keeps C linkage (smc_inner.h's extern "C").
#include "smc_inner.h"
#include "../../../core/smc_inner.c"
