"""Constant velocity on trafficloop's Kalman-smoothed state, in numpy.

    trafficloop run scenarios/suites/smoke.toml -p cv,python:examples/python/constant_velocity.py:ConstantVelocity

gives the same metrics as the built-in ``cv`` (one mode, probability 1,
starting at the smoothed present position).
"""
import numpy as np

import trafficloop


class ConstantVelocity(trafficloop.Predictor):
    def predict(self, batch: trafficloop.Batch) -> trafficloop.Prediction:
        steps = np.arange(1, batch.horizon + 1, dtype=np.float64)
        out = []
        for scene in batch:
            now = scene.smoothed_positions[scene.targets, -1]  # [N, 2]
            vel = scene.smoothed_velocities[scene.targets, -1]  # [N, 2]
            path = now[:, None, :] + vel[:, None, :] * (steps * scene.dt)[None, :, None]
            out.append(path[:, None])  # [N, 1, T, 2]
        modes = np.concatenate(out) if out else np.zeros((0, 1, batch.horizon, 2))
        return trafficloop.Prediction(modes=modes, probabilities=np.ones(modes.shape[:2]))
