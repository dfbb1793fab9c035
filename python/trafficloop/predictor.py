"""The base class of Python predictors."""
from __future__ import annotations

from typing import List, Union

from .views import Batch, Prediction


class Predictor:
    """A trajectory predictor trafficloop can run in its loop.

    Subclass it, take your options as keyword arguments of ``__init__``
    (``-p python:my_model.py:MyPredictor?checkpoint=w.pt&device=cuda`` calls
    ``MyPredictor(checkpoint="w.pt", device="cuda")``; values are strings)
    and implement :meth:`predict`.

    Class attributes:

    - ``frame``: ``"translate"`` (default; scene frame axes are the world's,
      origin at the focal agent's present position) or ``"focal-heading"``
      (x axis along the focal agent's heading).
    - ``lane_projection``: ``None`` (default) or a distance in metres in
      (0, 10]: trafficloop then redraws each returned mode that stays within
      that distance of a centerline path the agent can reach from its lane on
      that path (each point at its own arc length; the agent's present offset
      from the lane decays as ``lane-follow``'s). Modes farther from every
      path, pedestrians and agents no lane fits keep their points. A pair
      ``(max_offset_m, offroad_offset_m)`` also projects a mode that leaves
      the drivable area the agent is in from up to ``offroad_offset_m``
      (at most 10). DF-RNN's ``model.lane_projection`` is the same step.
    - ``lane_completion``: ``None`` (default) or ``(modes, min_separation_m)``:
      after the projection, each of ``lane-follow``'s modes for the agent
      whose end is more than ``min_separation_m`` metres from the end of
      every mode kept replaces one of the ``modes`` least likely returned
      modes (never the most likely), keeping its spread and sharing out its
      probability. A third number, ``max_acceleration_mps2``, also offers
      each branch with the agent keeping its present acceleration (when it
      speeds up; at most that many m/s²) to the road's speed limit, right
      after the branch at constant speed; a fourth,
      ``max_deceleration_mps2``, likewise for an agent slowing down (until
      it stands); a fifth, ``lane_change_s``, also offers the agent
      changing to each neighbour lane of its kind over that many seconds;
      a sixth, ``stop_deceleration_mps2``, the agent braking to stand
      before the stop line of the junction ahead when that needs at most
      that many m/s²; a seventh, ``road_speed_mps2``, each branch at the
      road's speed, speeding up at that rate to each lane's limit and
      braking in time for a lower one (0: off); an eighth,
      ``lane_change_drift_mps``, offers the lane change only onto a
      neighbour the agent moves towards at least that fast (0: every one). DF-RNN's ``model.lane_completion`` is the
      same step.
    - ``mode_ranking``: ``None`` (default) or ``(spread_m, lane_follow_m,
      lane_follow_weight)``: last, each mode's probability becomes the
      probability of the modes ending within about ``spread_m`` of its end
      (a Gaussian kernel), times 1 + ``lane_follow_weight`` times its
      nearness to ``lane-follow``'s ends (a kernel of ``lane_follow_m``),
      normalised; the modes are then ordered most likely first. The modes
      themselves do not change. A fourth number, ``standing_weight``, takes
      ``lane_follow_weight``'s place for an agent that stands
      (``lane-follow``'s most likely mode moves less than 0.5 m). DF-RNN's
      ``model.mode_ranking`` is the same step.
    """

    frame = "translate"
    lane_projection = None
    lane_completion = None
    mode_ranking = None

    def predict(self, batch: Batch) -> Union[Prediction, List[Prediction]]:
        """Forecasts every target of every scene of ``batch``.

        Return one :class:`Prediction` whose ``N`` runs over the targets of
        all scenes in order (``batch.num_targets``), or a list with one
        :class:`Prediction` per scene. ``K`` may be at most
        ``batch.num_modes`` and ``T`` must be ``batch.horizon``.
        """
        raise NotImplementedError(f"{type(self).__name__}.predict")
