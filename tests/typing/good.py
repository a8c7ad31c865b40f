"""Code a user writes, which mypy --strict must accept (tests/test_typing.py)."""

import numpy as np

import quadgait as qg

p = qg.Params(mass=400, friction=None, hip_offset=[0.5, 0.5, -0.5, -0.5], speed_source="commanded")
q = p.replace(ratio=1.3, body={"mass": 450.0}, gaits=[("walk", 0.75), ("trot", 0.5), ("gallop", 0.25)])
mass: float = q.body.mass
offsets: tuple[float, float, float, float] = q.body.hip_offset
dog = qg.Params.preset("dog", swing_time=0.3)
e = qg.Model(dog).energy(np.linspace(0.5, 3.0, 6), 0.75)
