// (resolved configuration) => immutable Model
//
// Reads the subject (data/subjects/*.toml), the implant (data/implants/*.toml), the activity
// (data/activities/*.toml) and the solver settings (data/solver.toml) through their dotted
// paths, checks every value against its rule (ConfigError names the file, key, value and rule;
// with Config::CollectProblems on, one ConfigError lists every problem found, one per line),
// builds the implant's contact geometry, places the components ("zero femur height", "zero
// patella height", MODEL.md §6) and sets ligament slack lengths from their strains at that
// reference pose.
#pragma once

#include "engine/model.h"
#include "model/config.h"
#include "model/shared_parts.h"

namespace genu {

// With `shared`, the implant geometry comes from (and goes to) that cache of immutable parts
// (model/shared_parts.h).
Model BuildModel(const Config& config, SharedParts* shared = nullptr);

// Signed depth (m) of the deepest cloud point of a contact pair at coordinates q: positive
// when penetrating, negative for the gap when apart (points outside the hull are ignored).
double DeepestPoint(const Model& model, const ContactPair& pair,
                    const Eigen::Matrix<double, kNq, 1>& q);

}  // namespace genu
