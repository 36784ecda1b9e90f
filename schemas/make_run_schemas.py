"""Writes the JSON Schemas (draft 2020-12) of `grainrig run SCENE --json`, one per scene kind
(schemas/run-<kind>.schema.json), from the field lists of the typed results (src/rig/*/result.rs,
src/lowamp/experiment/result.rs, src/scene/lowamp.rs). The schemas are the committed artefact
(tests/run_schema.rs checks the bundled scenes' output against them): counts are integers,
absent values are left out (never null), uncertainties are `<quantity>_uncertainty` beside
their quantity, and no key outside the list is accepted at the levels listed.
Run from the repository root: python3 schemas/make_run_schemas.py
"""
import json

NUM = {"type": "number"}
INT = {"type": "integer", "minimum": 0}
STR = {"type": "string"}
BOOL = {"type": "boolean"}
STRS = {"type": "array", "items": STR}
NUMS = {"type": "array", "items": NUM}
ANY_OBJ = {"type": "object"}


def obj(props, optional=(), extra=False):
    """An object with `props` (all required except `optional`), no other keys."""
    return {
        "type": "object",
        "properties": props,
        "required": sorted(k for k in props if k not in optional),
        "additionalProperties": extra,
    }


def arr(items):
    return {"type": "array", "items": items}


# Keys every run result carries: a title, its run time, the files written, notes.
COMMON = {"title": STR, "run_time_s": NUM, "files_written": STRS, "notes": STRS}
COMMON_OPT = ("files_written", "notes")

SPREAD = obj({"min": NUM, "mean": NUM, "max": NUM, "uncertainty": NUM}, optional=("uncertainty",))

LEDGER = obj({k: NUM for k in (
    "friction_j", "gravitational_j", "kinetic_rotational_j", "kinetic_translational_j",
    "local_damping_j", "reference_energy_j", "spring_normal_j", "spring_shear_j", "time_s",
    "viscous_normal_j", "viscous_shear_j", "wall_work_j")})

STEADY = obj({
    "cycles": INT, "input_power_w": NUM, "input_power_w_uncertainty": NUM, "power_w": NUM,
    "power_w_uncertainty": NUM, "relative_difference": NUM, "start_s": NUM, "steady": BOOL,
    "suggested_duration_s": NUM, "transient_excess_j": NUM, "transient_share": NUM,
}, optional=("suggested_duration_s",), extra=False)

CONTAINER_POINT = obj({
    "amplitude_m": NUM, "frequency_hz": NUM, "gamma": NUM, "time_step_s": NUM, "steps": INT,
    "power_w": NUM, "power_w_uncertainty": NUM, "dissipated_j": NUM,
    "friction_power_w": NUM, "friction_fraction": NUM, "viscous_power_w": NUM,
    "viscous_normal_power_w": NUM, "viscous_shear_power_w": NUM, "input_power_w": NUM,
    "wall_power_w": NUM, "ledger_window_power_w": NUM, "stored_energy_release_w": NUM,
    "ledger": LEDGER, "ledger_closure_rel_error": NUM, "ledger_residual_j": NUM,
    "particle_steps_per_s": NUM, "run_time_s": NUM, "files_written": STRS,
    "reference_power_w": NUM, "reference_friction_fraction": NUM,
    "rig_power_w": NUM, "rig_power_w_uncertainty": NUM, "rig_vs_ledger_rel_diff": NUM,
    "rig_vs_ledger_dissipation_rel_diff": NUM, "calibration_phase_rad": NUM,
    "rig_ceq_n_s_per_m": NUM, "rig_displacement_m": NUM, "coordination_number": NUM,
    "sliding_fraction": NUM, "halved_dt": ANY_OBJ, "steady": STEADY,
    "headline_power_w": NUM, "headline_power_w_uncertainty": NUM, "headline_steady": BOOL,
    "headline_basis": STR, "critical_time_step_s": NUM, "time_step_fraction": NUM,
    "phase_statistics": ANY_OBJ, "contact_properties": ANY_OBJ,
    "contact_law": obj({
        "kind": {"enum": ["hertz_mindlin", "prony_hertz"]}, "material_frequency_hz": NUM,
        "storage_modulus_pa": NUM, "loss_factor": NUM, "poisson_ratio": NUM,
        "normal_damping_ratio": NUM, "shear_damping_ratio": NUM, "prony_terms": INT,
        "relaxed_modulus_pa": NUM, "second_storage_modulus_pa": NUM, "second_loss_factor": NUM,
    }, optional=("prony_terms", "relaxed_modulus_pa", "second_storage_modulus_pa",
                 "second_loss_factor")),
}, optional=("critical_time_step_s", "time_step_fraction", "phase_statistics",
             "contact_properties", "contact_law", "reference_power_w", "reference_friction_fraction", "rig_power_w",
             "rig_power_w_uncertainty", "rig_vs_ledger_rel_diff",
             "rig_vs_ledger_dissipation_rel_diff", "calibration_phase_rad",
             "rig_ceq_n_s_per_m", "rig_displacement_m", "coordination_number",
             "sliding_fraction", "halved_dt", "steady", "files_written"))

CONTAINER = obj({
    **COMMON, "kind": {"const": "container"}, "time_step_s": NUM,
    "bed_file": STR, "bed_regenerated": BOOL, "bed_mean_contact_force_n": NUM,
    "bed_top_m": NUM, "bed_unbalanced_ratio": NUM, "box_mass_kg": NUM,
    "drive_mode": {"enum": ["prescribed", "shaker"]}, "lid": STR,
    "reference_source": STR, "points": arr(CONTAINER_POINT),
    "bed": ANY_OBJ, "bed_compaction": ANY_OBJ, "bed_note": STR,
    "bed_tiles": obj({
        "tiles": arr(INT), "tile_count": INT, "tile_packing_fraction": NUM,
        "tile_coordination_number": NUM, "joined_packing_fraction": NUM,
        "heal_taps": INT, "heal_steps": INT,
    }),
}, optional=COMMON_OPT + ("kind", "reference_source", "bed_note", "bed_tiles"))

SDOF_LOOP = obj({
    "label": STR, "friction_coefficient": NUM, "loss_factor_given": NUM,
    "energy_per_cycle_j": NUM, "energy_per_cycle_j_uncertainty": NUM,
    "coulomb_formula_energy_j": NUM, "viscous_formula_energy_j": NUM,
    "ledger_friction_work_j": NUM, "ledger_viscous_work_j": NUM,
    "loop_loss_factor": NUM, "loop_stiffness_n_per_m": NUM,
})
SDOF = obj({
    **COMMON, "kind": {"const": "sdof-slider"}, "amplitude_m": NUM, "frequency_hz": NUM,
    "normal_force_n": NUM, "stiffness_n_per_m": NUM, "loops": arr(SDOF_LOOP), "map": ANY_OBJ,
}, optional=COMMON_OPT + ("kind", "map"))

DROP = obj({
    **COMMON, "kind": {"const": "drop-test"},
    "coefficient_of_restitution": NUM, "contact_dissipated_j": NUM, "contact_duration_s": NUM,
    "energy_ledger_closure": NUM, "impact_velocity_m_s": NUM,
    "impact_velocity_m_s_uncertainty": NUM, "instantaneous_modulus_pa": NUM,
    "material_source": STR, "peak_force_n": NUM, "peak_overlap_m": NUM,
    "rebound_time_step_error_m_s": NUM, "rebound_velocity_m_s": NUM,
    "rebound_velocity_m_s_uncertainty": NUM, "scene_impact_velocity_m_s": NUM,
    "simulated_rebound_velocity_m_s": NUM, "steps": INT, "temperature_c": NUM,
    "thesis": ANY_OBJ, "time_step_s": NUM, "time_step_study": arr(ANY_OBJ),
}, optional=COMMON_OPT + ("kind", "thesis", "rebound_time_step_error_m_s"))

LOOP = obj({
    "frequency_hz": NUM, "cycles": INT, "stiffness_n_per_m": SPREAD, "loss_factor": SPREAD,
    "loss_factor_raw": NUM, "loss_offset": NUM, "energy_per_cycle_j": SPREAD, "power_w": NUM,
    "displacement_amplitude_m": NUM, "force_amplitude_n": NUM, "particles": INT,
    "stiffness_per_particle_n_per_m": NUM, "average_stiffness_per_particle_n_per_m": NUM,
    "per_cycle": arr(obj({k: NUM for k in (
        "start_s", "energy_j", "stiffness_n_per_m", "intercept_n", "displacement_amplitude_m",
        "force_amplitude_n", "max_strain_energy_j", "loss_factor")})),
})
PARTICLE = obj({
    **COMMON, "kind": {"const": "particle-rig"}, "analysis": LOOP,
    "average_stiffness_eq_5_9_n_per_m": NUM, "bias_preload_n": NUM,
    "configured_loss_factor": NUM, "configured_stiffness_per_particle_n_per_m": NUM,
    "cycles": INT, "displacement_amplitude_m": NUM, "energy_per_cycle_j": NUM,
    "frequency_hz": NUM, "loss_factor": NUM, "loss_factor_uncertainty": NUM,
    "loss_factor_dt_halving_error": NUM, "loss_factor_max": NUM, "loss_factor_min": NUM,
    "loss_factor_offset": NUM, "loss_factor_rate_doubling_error": NUM, "loss_factor_raw": NUM,
    "particles": INT, "reference": ANY_OBJ, "shaker_amplitude_m": NUM, "shape_factor": NUM,
    "spheres": BOOL, "stiffness_dt_halving_error_fraction": NUM, "stiffness_error_fraction": NUM,
    "stiffness_per_particle_n_per_m": NUM, "stiffness_per_particle_n_per_m_uncertainty": NUM,
    "stiffness_rate_doubling_error_fraction": NUM, "time_step_s": NUM,
    "total_stiffness_n_per_m": NUM, "total_stiffness_max_n_per_m": NUM,
    "total_stiffness_min_n_per_m": NUM, "warnings": STRS,
}, optional=COMMON_OPT + ("kind", "reference", "shape_factor", "loss_factor_dt_halving_error",
                          "loss_factor_rate_doubling_error", "stiffness_dt_halving_error_fraction",
                          "stiffness_rate_doubling_error_fraction", "stiffness_error_fraction",
                          "loss_factor_uncertainty", "stiffness_per_particle_n_per_m_uncertainty"))

# The lowamp outcome is wide (model inputs, the C_eq table, the comparison with PFC): its
# top level is typed loosely (numbers, strings, objects, arrays), with the blocks checked.
LOWAMP_ROW = obj({
    "amplitude_m": NUM, "frequency_hz": NUM, "gamma": NUM, "low_amplitude": BOOL,
    "ceq_n_s_per_m": NUM, "ceq_constant_material_n_s_per_m": NUM, "power_w": NUM,
    "power_constant_material_w": NUM, "residual_mass_relative_error": NUM,
    "truncation_relative_error": NUM,
})
LOWAMP = {
    "type": "object",
    "properties": {
        **COMMON, "kind": {"const": "lowamp"}, "ceq_table": arr(LOWAMP_ROW),
        "modes_used": INT, "truncation_check_modes": INT, "comparison": ANY_OBJ,
        "dem": ANY_OBJ, "input_scenarios": arr(ANY_OBJ),
    },
    "required": ["title", "run_time_s", "ceq_table", "modes_used"],
    "additionalProperties": {"type": ["number", "string", "boolean", "object", "array"]},
}

KINDS = {
    "container": CONTAINER,
    "sdof-slider": SDOF,
    "drop-test": DROP,
    "particle-rig": PARTICLE,
    "lowamp": LOWAMP,
}

if __name__ == "__main__":
    for kind, body in KINDS.items():
        schema = {
            "$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": f"grainrig run --json, kind = \"{kind}\"",
            **body,
        }
        with open(f"schemas/run-{kind}.schema.json", "w", encoding="utf-8") as f:
            json.dump(schema, f, indent=2, ensure_ascii=False)
            f.write("\n")
        print(f"schemas/run-{kind}.schema.json")
