"""Session-wide test settings.

When the test process has loaded pythonfmu FMUs, it ends with pytest's own exit status but without
interpreter finalisation (see :func:`railfmu.cli.exit_hard_if_fmus_loaded`): tearing down an interpreter
that hosts FMU slaves has been seen to abort the process after all work was done. The summary is
printed and every report is written before this hook runs.
"""
_status: dict[str, int] = {}


def pytest_sessionfinish(session, exitstatus):
    _status["code"] = int(exitstatus)


def pytest_unconfigure(config):
    if "code" in _status:
        from railfmu.cli import exit_hard_if_fmus_loaded
        exit_hard_if_fmus_loaded(_status["code"])
