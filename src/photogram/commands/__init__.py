"""Sub-commands of ``photogram`` that live outside ``cli.py``.

Commands own no algorithm: each turns its options into a :class:`photogram.config.PipelineConfig` (or a
library call's options) and calls the library; ``_common.py`` holds the shared argument types and
helpers. They sit above :mod:`photogram.pipeline` and below ``cli.py``.

Each module here has ``register(commands)`` which adds its sub-parser(s) to the ``argparse`` sub-parser
collection and sets ``func`` to a handler ``(argparse.Namespace) -> int``. The handlers import the library
lazily so that ``photogram --help`` stays fast. ``cli.py`` lists the modules in ``COMMAND_MODULES``.
"""
