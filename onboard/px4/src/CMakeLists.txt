# SPDX-License-Identifier: MIT
# Copyright (c) the smc_offboard authors. Our own code, not PX4's; see onboard/LICENSE.
#
# EXTERNAL_MODULES_LOCATION=<this repo>/onboard/px4: PX4's top-level CMakeLists.txt adds this
# directory (`add_subdirectory(${EXTERNAL_MODULES_LOCATION}/src external_modules)`).
add_subdirectory(smc_att_control)
