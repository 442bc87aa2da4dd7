"""The paper's robot (section 2.1) and the planar 3-PRP preset."""

from __future__ import annotations

from .. import _core
from ..kinematics import PlanarPRP3, SpatialPRP3


def robot() -> SpatialPRP3:
    """The paper's robot read as a spatial translational 3-PRP (docs/readings.md §2).

    Vertical rails at the vertices of an equilateral triangle of side BC = 275 mm
    (circumradius 158.77 mm), links of 500 mm, platform circumradius 38 mm (all printed
    in section 2.1); leg 3's rail on +x (0°), legs 1 and 2 at 120° and 240°, mirror images
    about the x–z plane so q1 ≡ q2 on the paper's y = 0 path (section 4: legs 1 and 2
    "are symmetric and their trajectories are equal"); carriages above the platform;
    q_i = carriage height, mm; joint → motor factor 1 deg/mm (section 4). At
    (305, 0, −450) mm the carriages stand at q ≈ (−125.1, −125.1, 14.8) mm.
    """
    robot: SpatialPRP3 = SpatialPRP3._wrap(_core.paper_robot())
    return robot


def planar_robot() -> PlanarPRP3:
    """The textbook planar 3-PRP preset (prp3's choice; the paper prints no planar layout).

    Rails along the sides of an equilateral base triangle of circumradius 250 mm
    (inradius 125 mm), rail i on the side whose outward normal points at θ_i = −90°, 30°,
    150°, running counter-clockwise; slot i through the platform point at 40 mm and θ_i,
    tilted 30° from radial (radial slots all pass through the centre, a degenerate case
    with no parallel singularity). q = 0 at the home pose (0, 0, 0°); serial
    singularities at φ = 60° and −120°; length scale ℓ = 125 mm. Pose (x, y) mm, φ deg.
    """
    robot: PlanarPRP3 = PlanarPRP3._wrap(_core.paper_planar_robot())
    return robot
