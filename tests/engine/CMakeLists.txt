genu_test(engine_tests
  SOURCES
    balance_test.cc
    bearing_test.cc
    build_bearing_test.cc
    config_test.cc
    contact_test.cc
    controller_test.cc
    convex_hull_test.cc
    embedded_test.cc
    ground_reaction_test.cc
    implant_mesh_test.cc
    implant_parametric_test.cc
    inverse_test.cc
    kane_crosscheck_test.cc
    model_builder_test.cc
    outputs_test.cc
    ligament_test.cc
    measured_activity_test.cc
    polynomial_surface_test.cc
    posture_test.cc
    simulate_guards_test.cc
    time_series_test.cc
    trial_table_test.cc
    stl_test.cc
    wrapping_test.cc
  LIBS genu_model
  LABELS unit)

# The whole default deep knee bend, several times (physiology and convergence).
genu_test(simulate_tests SOURCES simulate_test.cc LIBS genu_model LABELS physics)

# Every implant family's deep knee bend and its signature (docs/implants.md).
genu_test(implant_families_tests SOURCES implant_families_test.cc LIBS genu_model LABELS physics)

# The activities of MODEL.md §7 (docs/activities.md): each run, and their elements by hand.
genu_test(activities_tests SOURCES activities_test.cc LIBS genu_model LABELS physics)

# A short measured-motion run on the shared Grand Challenge data (skips without them).
genu_test(measured_simulate_tests SOURCES measured_simulate_test.cc LIBS genu_calibrate LABELS physics)

# The inverse solution on the whole model: settled states and a forward bend fed back through it
# (minutes under the sanitizers, so not in the unit binary).
genu_test(inverse_model_tests SOURCES inverse_model_test.cc LIBS genu_model LABELS physics)
