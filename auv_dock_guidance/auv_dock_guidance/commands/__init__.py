"""Sub-commands of ``auv-dock`` that need only the guidance package: ``plan`` and ``compare``, one
module each with ``register(subparsers)``, registered in setup.py's ``auv_dock.commands``
entry-point group (``auv_dock_guidance.cli``)."""
