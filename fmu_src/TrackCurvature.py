"""FMU TrackCurvature: curvature and cant along the distance travelled (railfmu.models.track)."""
from railfmu.fmu.adapter import ModelSlave
from railfmu.models.track import TrackCurvature as _Model
from railfmu.parameters.track_layout import track_layout_default


class TrackCurvature(ModelSlave):
    model_class = _Model
    parameter_set = track_layout_default
    default_stop_time = 30.0
