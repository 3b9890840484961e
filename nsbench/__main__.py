"""`python -m nsbench [overrides]`: one run, or a sweep with +sweep=NAME."""

import importlib.util
import sys

# launcher option -> (the Hydra plugin it needs, what installs it). hydra-ray-launcher pins
# cloudpickle<3 against joblib's >=3; it runs with cloudpickle 3 (tests/integration/test_engines.py),
# so it is installed without its pins (as the Makefile does)
RAY = 'pip install -e ".[ray]" && pip install --no-deps "hydra-ray-launcher==1.2.2"'
LAUNCHER_PLUGINS = {"local": ("hydra_plugins.hydra_joblib_launcher", 'pip install -e ".[local]"'),
                    "slurm": ("hydra_plugins.hydra_submitit_launcher", 'pip install -e ".[slurm]"'),
                    "submitit_local": ("hydra_plugins.hydra_submitit_launcher", 'pip install -e ".[slurm]"'),
                    "ray": ("hydra_plugins.hydra_ray_launcher", RAY)}


def _missing_launcher(argv) -> str | None:
    """One line for a launcher= whose plugin is not installed (Hydra would list its own)."""
    for arg in argv:
        if arg.startswith("launcher="):
            for name in arg.split("=", 1)[1].split(","):
                module, install = LAUNCHER_PLUGINS.get(name, (None, None))
                if module and (importlib.util.find_spec("hydra_plugins") is None
                               or importlib.util.find_spec(module) is None):
                    return f"launcher={name} needs its Hydra plugin: {install}"
    return None


def _kernels_from_command_line(argv) -> None:
    """kernels=pinned|native takes effect only before numpy and torch load (nsbench/core/kernels.py),
    so it is read from the command line before Hydra composes the config (which checks it)."""
    from nsbench.core import kernels

    for arg in argv:
        key, sep, value = arg.lstrip("+~").partition("=")
        value = value.strip("'\"")
        if sep and key == "kernels" and value in kernels.POLICIES:
            kernels.apply(value)


def _entry() -> None:
    if set(sys.argv[1:]) & {"--help", "-h"}:  # the groups listed in a fraction of Hydra's time
        from nsbench.launch import usage

        if usage.own_config_folder(sys.argv[1:]) is None and usage.print_help():
            return  # a folder of the user's own (--config-dir ...): Hydra lists its groups too
    _kernels_from_command_line(sys.argv[1:])
    from nsbench.launch import spelling

    misspelt = spelling.misspelt(sys.argv[1:])
    if misspelt:  # before Hydra, whose own hint (+key=...) names a key validation refuses
        print(f"nsbench: error: {misspelt}", file=sys.stderr)
        sys.exit(2)
    if "--plan" in sys.argv[1:]:  # what a launch would cost, before it runs (nsbench/launch/plan.py)
        from nsbench.launch import plan

        try:
            sys.exit(plan.main(sys.argv[1:]))
        except Exception as exc:  # a bad override: one line, as for a launch
            print(f"nsbench: error: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}", file=sys.stderr)
            sys.exit(2)
    missing = _missing_launcher(sys.argv[1:])
    if missing:
        print(f"nsbench: error: {missing}", file=sys.stderr)
        sys.exit(2)
    from nsbench.launch import cli

    try:
        cli.main()
    except SystemExit as exc:
        # Hydra reports composition errors (unknown group option, unknown key) with exit 1
        # before our task starts; they are config errors like ours, so they exit 2 too.
        if exc.code == 1 and not cli.TASK_STARTED:
            sys.exit(2)
        raise


if __name__ == "__main__":
    _entry()
