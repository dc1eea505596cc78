"""Sub-commands of ``auv-dock`` that need the simulator, one module each with
``register(subparsers)``, registered in setup.py's ``auv_dock.commands`` entry-point group
(``auv_dock_guidance.cli`` builds the command from every installed package's entry points).

Each ``register`` adds its parser and sets ``handler`` (``args -> exit status``) as a default.
"""
