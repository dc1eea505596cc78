"""Sub-commands of ``auv-dock``: one module each, with ``register(subparsers)``.

Each ``register`` adds its parser and sets ``handler`` (``args -> exit status``) as a default.
"""

#: Modules of this package that ``auv-dock`` registers, in help order.
COMMAND_MODULES = ("demo", "plan", "sitl", "compare", "campaign", "report", "replay", "recover")
