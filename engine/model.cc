#include "engine/model.h"

namespace genu {

const char* BodyName(int body) {
  static const char* names[kNumBodies] = {"foot",    "tibia",  "insert", "femur",
                                          "patella", "pelvis", "pin",    "toes"};
  return names[body];
}

const char* CoordinateName(int coordinate) {
  static const char* names[kNq] = {"knee_flexion",     "knee_adduction", "knee_rotation", "knee_tx",
                                   "knee_ty",          "knee_tz",        "pf_flexion",    "pf_tilt",
                                   "pf_spin",          "pf_tx",          "pf_ty",         "pf_tz",
                                   "bearing_rotation", "pin_rotation"};
  return names[coordinate];
}

}  // namespace genu
