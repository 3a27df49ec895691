// The sonar emulator's wire side (library auvsil_sonar_wire, linked by the node and the
// tests): SonarReadings and FLS images to their LCM messages. The emulator library
// (auvsil_sonar_lib) holds plain structs only and knows no message type.
#pragma once

#include "auvsil/sensors/fls_image.hpp"
#include "auvsil/sensors/sonar.hpp"
#include "auvsil/sonar_image_t.hpp"
#include "auvsil/sonar_ranges_t.hpp"
#include "auvsil/sonar_truth_t.hpp"

namespace auvsil::sensors {

// Fills the LCM messages (utime left to the publisher): what the sonars measure, and the
// truth behind it. Every echo is STATUS_VALID, kNone STATUS_NO_ECHO, kInvalid
// STATUS_INVALID; the hit labels (HIT_BOTTOM, HIT_ICE) go to SONAR_TRUTH only.
void to_message(const SonarReadings& readings, sonar_ranges_t& msg);
void to_truth_message(const SonarReadings& readings, sonar_truth_t& msg);

// The FLS_IMAGE message of imager.config().message: png-polar from img.polar_png, else png
// from img.png, with the picture's geometry (FlsImager::geometry()).
void to_message(const FlsImager& imager, const FlsImage& img, sonar_image_t& msg);

}  // namespace auvsil::sensors
