// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Umbrella header of batdeck's firmware-safe part: everything here is header-only,
/// allocation-free, exception-free and uses single precision only. Host-only tools live in
/// batdeck/host/ and batdeck/sim/ and are never included from here.

#include "batdeck/control/direction_controller.hpp"
#include "batdeck/control/exploration.hpp"
#include "batdeck/control/oa_controller.hpp"
#include "batdeck/control/obstacle_picture.hpp"
#include "batdeck/control/random.hpp"
#include "batdeck/control/setpoint.hpp"
#include "batdeck/core/detection.hpp"
#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/core/status.hpp"
#include "batdeck/core/units.hpp"
#include "batdeck/dsp/adaptive_pipeline.hpp"
#include "batdeck/dsp/box.hpp"
#include "batdeck/dsp/ema.hpp"
#include "batdeck/dsp/first_peak.hpp"
#include "batdeck/dsp/frame_checks.hpp"
#include "batdeck/dsp/magnitude.hpp"
#include "batdeck/dsp/noise_floor.hpp"
#include "batdeck/dsp/pipeline.hpp"
#include "batdeck/dsp/pipeline_settings.hpp"
#include "batdeck/dsp/ringdown.hpp"
#include "batdeck/dsp/ringdown_template.hpp"
#include "batdeck/hal/crosstalk.hpp"
#include "batdeck/hal/measurement.hpp"
#include "batdeck/hal/port.hpp"
#include "batdeck/hal/schedule.hpp"
#include "batdeck/hal/sensing_loop.hpp"
#include "batdeck/hal/sensor_array.hpp"
#include "batdeck/profile/arch.hpp"
#include "batdeck/version.hpp"
