# SPDX-License-Identifier: MIT
# Copyright (c) the smc_offboard authors. Our own code, not PX4's; see onboard/LICENSE.
#
# smc_att_control: the sliding-mode inner law (onboard/core/smc_inner.{h,c}) as a PX4 module
# replacing mc_att_control + mc_rate_control. Built into the px4 binary by default; with
# -DSMC_ATT_CONTROL_DYNAMIC=ON (posix only) as a loadable smc_att_control.px4mod for `dyn`.
set(SMC_CORE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../../core)

option(SMC_ATT_CONTROL_DYNAMIC "Build smc_att_control as a dynamic module (posix: dyn)" OFF)
set(SMC_ATT_CONTROL_OPTIONS)
if(SMC_ATT_CONTROL_DYNAMIC)
	set(SMC_ATT_CONTROL_OPTIONS DYNAMIC)
endif()

px4_add_module(
	MODULE modules__smc_att_control
	MAIN smc_att_control
	STACK_MAIN 2000
	INCLUDES
		${SMC_CORE_DIR}
	SRCS
		smc_att_control.cpp
		smc_inner_unit.cpp
	${SMC_ATT_CONTROL_OPTIONS}
)
