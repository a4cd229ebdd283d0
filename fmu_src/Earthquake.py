"""FMU Earthquake: ground acceleration from a record or a synthetic motion (railfmu.models.earthquake)."""
from railfmu.fmu.adapter import ModelSlave
from railfmu.models.earthquake import Earthquake as _Model
from railfmu.parameters.earthquake import earthquake_default


class Earthquake(ModelSlave):
    model_class = _Model
    parameter_set = earthquake_default
    default_step_size = 5e-3
    default_stop_time = 25.0
