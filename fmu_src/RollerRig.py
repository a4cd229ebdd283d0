"""FMU RollerRig: the Anyakwo (2012) bogie on tangent track or on a roller rig (railfmu.models.roller_rig)."""
from railfmu.fmu.adapter import ModelSlave
from railfmu.models.roller_rig import RollerRig as _Model


class RollerRig(ModelSlave):
    model_class = _Model
    parameter_sets = ("anyakwo2012_full", "anyakwo2012_rig", "anyakwo2012_rig_physical")
    default_stop_time = 5.0
