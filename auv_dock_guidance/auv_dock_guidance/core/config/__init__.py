"""Validated configuration (docs/conventions.md §4): every YAML file of the project is read through
this package; its public names are re-exported here."""

from __future__ import annotations

from .model import (ANGLE_DEG, BODY_M, CONFIG_DIR_ENV, ConfigError, ConfigLoader, DEPTH_M,
                    DIFFUSION_M2_S, DISTANCE_M, DURATION_S, DockPose, FREQUENCY_HZ, GAIN,
                    GRAVITY_M_S2, HYDRODYNAMIC, INERTIA_KG_M2, Limits, MASS_KG, MOMENT_NM,
                    MOMENT_RATE_NM_S, NOISE_COEFFICIENT_1_M2, NoFlyZone, Objective, POSITION_M,
                    QUANTITIES, Quantity, RATE_DEG_S, SPEED_M_S, Scenario, SimVehicleParams,
                    StartState, StationParams, THRUST_N, THRUST_RATE_N_S, UnknownNameError,
                    VehicleParams, WEIGHT, check_value, default_config_dir, describe_range,
                    display_path, from_mapping, load_scenario, load_settings, load_sim_vehicle,
                    load_station, load_vehicle, read_yaml, scenario_names, yaml_load)

__all__ = [
    "ANGLE_DEG", "BODY_M", "CONFIG_DIR_ENV", "ConfigError", "ConfigLoader", "DEPTH_M",
    "DIFFUSION_M2_S", "DISTANCE_M", "DURATION_S", "DockPose", "FREQUENCY_HZ", "GAIN",
    "GRAVITY_M_S2", "HYDRODYNAMIC", "INERTIA_KG_M2", "Limits", "MASS_KG", "MOMENT_NM",
    "MOMENT_RATE_NM_S", "NOISE_COEFFICIENT_1_M2", "NoFlyZone", "Objective", "POSITION_M",
    "QUANTITIES", "Quantity", "RATE_DEG_S", "SPEED_M_S", "Scenario", "SimVehicleParams",
    "StartState", "StationParams", "THRUST_N", "THRUST_RATE_N_S", "UnknownNameError",
    "VehicleParams", "WEIGHT", "check_value", "default_config_dir", "describe_range",
    "display_path", "from_mapping", "load_scenario", "load_settings", "load_sim_vehicle",
    "load_station", "load_vehicle", "read_yaml", "scenario_names", "yaml_load"
]
