"""18 — Results as tables: every result object's ``to_dict()`` is a set of equal-length
columns that ``pandas.DataFrame`` takes, and ``to_pandas()`` builds the frame itself
(indexed by time where there is one, units and metadata in ``attrs``). Reprs are short.

pandas is optional: ``pip install pandas`` (or ``prp3[interop]``).
"""

import prp3

traj = prp3.paper.gate_path().sample(n=3001)
jt = prp3.paper.robot().joint_trajectory(traj)
print(traj)  # a short repr: samples, span, end points
print(jt)

try:
    import pandas as pd
except ImportError:
    print("pandas is not installed: to_dict() still gives the columns", sorted(jt.to_dict())[:4], "...")
else:
    joints = jt.to_pandas()  # indexed by t (s); q1..q3 in mm, motor angles in deg
    print(joints[["q1", "q3", "motor3_angle"]].describe().loc[["min", "max"]])
    # Plain pandas from here: the platform speed at the joints' fastest instant.
    speed = (traj.to_pandas()[["vx", "vy", "vz"]] ** 2).sum(axis=1) ** 0.5
    fastest = joints["q3_dot"].abs().idxmax()
    print(f"joint 3 is fastest at t = {fastest:.4f} s, the platform moving at {speed[fastest] / 1000:.2f} m/s")
    assert pd.DataFrame(jt.to_dict()).shape == (3001, 19)
