"""One module per pipeline step: the only code that reads a step's input files and writes its outputs.

Every step of the paper has one home here (see docs/design.md, "Module layout"):

- a frozen ``Settings`` dataclass whose fields are the step's tunable settings, each declared with
  :func:`swarmkit.settings.setting`: the **only** place a default lives. The CLI builds its options from it
  (:func:`~swarmkit.settings.add_settings_arguments`) and the workflow schema's defaults are tested equal
  to it (``tests/test_settings.py``);
- ``run(settings, inputs, outputs)``: reads the inputs, calls the core (which takes arrays and objects, never
  paths), writes the outputs atomically.

The core functions live in the domain modules (``swarmkit.model1.estimator``, ``swarmkit.optimize.optimizer``,
``swarmkit.evolution`` ...). A step's CLI command is declared here too, as ``CLI = StepCommand(run, Settings,
Inputs, Outputs)`` (:mod:`swarmkit.cli_steps`): its options are the fields of those classes, and
``swarmkit.commands`` only registers it.
"""
