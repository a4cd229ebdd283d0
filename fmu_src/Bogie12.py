"""FMU Bogie12: the Cheng (2012) 12-DOF bogie on curved, canted track (railfmu.models.bogie12)."""
from railfmu.fmu.adapter import ModelSlave
from railfmu.models.bogie12 import Bogie12 as _Model


class Bogie12(ModelSlave):
    model_class = _Model
    parameter_set = "cheng2012"
    default_stop_time = 5.0
