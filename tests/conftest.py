import pytest

import mrrotor as mr


@pytest.fixture
def steel():
    return mr.Material(density=7800.0, youngs_modulus=206.7e9, poisson_ratio=0.3)
