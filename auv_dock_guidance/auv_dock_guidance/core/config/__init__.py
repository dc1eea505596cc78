"""Validated configuration (docs/conventions.md §4): every YAML file of the project is read through
this package.

- :mod:`.validation`: :class:`ConfigError` (one line naming file and key), the sane ranges of
  physical quantities (:class:`Quantity`: ``POSITION_M``, ``THRUST_N``, ...), :func:`from_mapping`
  and :func:`check_value`;
- :mod:`.files`: the YAML 1.2 loader (:class:`ConfigLoader`, :func:`read_yaml`), the configuration
  directory (:func:`default_config_dir`, ``$AUV_DOCK_CONFIG_DIR``), names -> files and
  :func:`load_settings`;
- :mod:`.model`: the vehicle (reduced model and actuators), station and scenario types and their
  loaders.

The public names of the three modules are re-exported here (``from auv_dock_guidance.core.config
import load_scenario``). The simulator's 6-DoF model (a vehicle file's ``sim:`` section) is read by
``auv_dock_sim.core.sim_params``.
"""

from __future__ import annotations

from .files import (
    CONFIG_DIR_ENV,
    ConfigLoader,
    default_config_dir,
    load_node_settings,
    load_settings,
    read_yaml,
    scenario_names,
    yaml_load,
)
from .model import (
    Actuators,
    DockPose,
    Limits,
    NoFlyZone,
    Objective,
    Scenario,
    StartState,
    StationParams,
    VehicleParams,
    load_scenario,
    load_station,
    load_vehicle,
)
from .online import (
    SOUND_SPEED_M_S,
    THESIS_NOISE_COEFFICIENT,
    DataclassInstance,
    OnlineScenario,
    UsblSettings,
    apply_overrides,
    load_online,
)
from .validation import (
    ANGLE_DEG,
    BODY_M,
    COUPLING,
    DEPTH_M,
    DIFFUSION_M2_S,
    DISTANCE_M,
    DRAG,
    DURATION_S,
    FREQUENCY_HZ,
    GAIN,
    GRAVITY_M_S2,
    HYDRODYNAMIC,
    INERTIA_KG_M2,
    MASS_KG,
    MOMENT_NM,
    MOMENT_RATE_NM_S,
    NOISE_COEFFICIENT_1_M2,
    POSITION_M,
    QUANTITIES,
    RATE_DEG_S,
    SPEED_M_S,
    THRUST_N,
    THRUST_RATE_N_S,
    WEIGHT,
    ConfigError,
    Quantity,
    UnknownNameError,
    check_value,
    describe_range,
    display_path,
    format_number,
    from_mapping,
)

__all__ = [
    "DataclassInstance",
    "ANGLE_DEG",
    "Actuators",
    "BODY_M",
    "CONFIG_DIR_ENV",
    "COUPLING",
    "ConfigError",
    "ConfigLoader",
    "DEPTH_M",
    "DIFFUSION_M2_S",
    "DISTANCE_M",
    "DRAG",
    "DURATION_S",
    "DockPose",
    "FREQUENCY_HZ",
    "GAIN",
    "GRAVITY_M_S2",
    "HYDRODYNAMIC",
    "INERTIA_KG_M2",
    "Limits",
    "MASS_KG",
    "MOMENT_NM",
    "MOMENT_RATE_NM_S",
    "NOISE_COEFFICIENT_1_M2",
    "NoFlyZone",
    "Objective",
    "OnlineScenario",
    "POSITION_M",
    "QUANTITIES",
    "Quantity",
    "RATE_DEG_S",
    "SOUND_SPEED_M_S",
    "SPEED_M_S",
    "Scenario",
    "StartState",
    "StationParams",
    "THESIS_NOISE_COEFFICIENT",
    "THRUST_N",
    "THRUST_RATE_N_S",
    "UnknownNameError",
    "UsblSettings",
    "apply_overrides",
    "VehicleParams",
    "WEIGHT",
    "check_value",
    "default_config_dir",
    "describe_range",
    "display_path",
    "format_number",
    "from_mapping",
    "load_node_settings",
    "load_online",
    "load_scenario",
    "load_settings",
    "load_station",
    "load_vehicle",
    "read_yaml",
    "scenario_names",
    "yaml_load",
]
