"""Sub-commands of ``photogram`` that live outside ``cli.py``.

Each module here has ``register(commands)`` which adds its sub-parser(s) to the ``argparse`` sub-parser
collection and sets ``func`` to a handler ``(argparse.Namespace) -> int``. The handlers import the library
lazily so that ``photogram --help`` stays fast. ``cli.py`` lists the modules in ``COMMAND_MODULES``.
"""
