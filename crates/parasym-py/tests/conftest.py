import numpy as np
import pytest

import parasym


@pytest.fixture(scope="session")
def catapult_model():
    """3,000 random catapult shots collected through the Gymnasium interface, learned with the
    paper's catapult settings."""
    from parasym.envs import CatapultEnv

    env = CatapultEnv()
    data = parasym.collect(env, 3_000, seed=1)
    return data, parasym.learn(data, preset="catapult", seed=1)


def cannon_manifest():
    return parasym.Manifest(
        ["target.x", "target.down"],
        [("fire", [("angle", 0.0, 1.0)]), ("lift", [])],
    )
