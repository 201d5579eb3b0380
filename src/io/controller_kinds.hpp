// SPDX-License-Identifier: Apache-2.0
#pragma once
// The schema of every [controller] kind (control::ControllerParams), one file each in kinds/.
// A new kind's schema file is included here.
#include "kinds/none.hpp"
#include "kinds/open_loop.hpp"
#include "kinds/pd_pwm.hpp"
#include "kinds/predictive.hpp"
#include "kinds/switched.hpp"
