"""The perceived world of the arm motion server, for rostests and benches (snake_ik issue 13, snake_vision servo):
- occupied cells from /arm_motion/occupied_cells as an N x 3 array (the product's world frame, odom);
- insertion_goal(): the hole in the wall and the plate behind it FOUND IN THOSE CELLS (a plane fit, the largest
  enclosed empty circle in it, a circle fit to its rim), so that a goal needs no knowledge of where the robot stands;
- rim_coverage(): occupied cells around the hole's rim by sector, against the scene geometry (tests only).
numpy only; nothing here reads sim/ (the caller maps frames where it compares with the truth)."""
import math

import numpy as np

# plate_behind_wall (config/scenes/plate_behind_wall.yaml), true odom: the wall's front face, the hole.
WALL_FRONT_X = 1.44
HOLE_CENTRE = np.array([1.45, 0.0, 1.045])
HOLE_RADIUS = 0.075
PLATE_FACE_X = 1.80
TOOL_TO_PROBE_END = 0.072  # tool0 -> the probe's contact face along tool x (config/arm.yaml end_effector.probe)


def cells_array(cloud):
    """sensor_msgs/PointCloud2 of x y z float32 (the server's occupied cells) -> N x 3 float array."""
    n = cloud.width * cloud.height
    if n == 0:
        return np.zeros((0, 3))
    offsets = {f.name: f.offset for f in cloud.fields}
    raw = np.frombuffer(bytes(cloud.data), dtype=np.uint8).reshape(n, cloud.point_step)
    cols = [np.frombuffer(raw[:, offsets[a]:offsets[a] + 4].tobytes(), dtype="<f4") for a in "xyz"]
    return np.stack(cols, axis=1).astype(float)


def transform_points(T, points):
    """4 x 4 homogeneous transform applied to N x 3 points."""
    return points @ T[:3, :3].T + T[:3, 3]


def _fit_plane(points, rng, iterations=400, tolerance=0.008):
    """RANSAC plane with its normal within 25 deg of +x: (normal towards +x, offset d: n.p = d, inlier mask)."""
    best = (None, None, np.zeros(len(points), dtype=bool))
    if len(points) < 3:
        return best
    for _ in range(iterations):
        a, b, c = points[rng.choice(len(points), 3, replace=False)]
        n = np.cross(b - a, c - a)
        if np.linalg.norm(n) < 1e-9:
            continue
        n /= np.linalg.norm(n)
        if n[0] < 0:
            n = -n
        if n[0] < math.cos(math.radians(25.0)):
            continue
        inliers = np.abs(points @ n - n @ a) < tolerance
        if inliers.sum() > best[2].sum():
            best = (n, n @ a, inliers)
    n, d, inliers = best
    if n is None:
        return best
    # Least squares refinement on the inliers.
    p = points[inliers]
    centre = p.mean(axis=0)
    _, _, vt = np.linalg.svd(p - centre)
    n = vt[2] if vt[2][0] > 0 else -vt[2]
    return n, n @ centre, np.abs(points @ n - n @ centre) < tolerance


def find_hole(cells, expected_radius=HOLE_RADIUS, seed=13):
    """The wall ahead of the arm and the hole in it, from occupied cells (product frame).  Returns a dict with
    normal (into the wall, ~+x), centre (hole centre on the front face), radius, sectors_seen, or None."""
    rng = np.random.default_rng(seed)
    sel = cells[(cells[:, 0] > 1.1) & (cells[:, 0] < 1.9) & (np.abs(cells[:, 1]) < 0.6) & (cells[:, 2] > 0.75) &
                (cells[:, 2] < 1.35)]
    if len(sel) > 6000:  # 5 mm cells: a subsample is plenty for the plane and the hole
        sel = sel[rng.choice(len(sel), 6000, replace=False)]
    n, d, inliers = _fit_plane(sel, rng, iterations=150)
    if n is None or inliers.sum() < 50:
        return None
    # The frontmost plane is the wall (the plate behind it is small): take the plane found if most cells ahead
    # of it are few; else refit on the cells in front.
    wall = sel[inliers]
    up = np.array([0.0, 0.0, 1.0])
    u = np.cross(up, n)
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    origin = n * d
    uv = np.stack([(wall - origin) @ u, (wall - origin) @ v], axis=1)
    # Largest empty circle among candidate centres near the arm's axis height, enclosed by cells all round: a coarse
    # grid, then a fine one around the best.
    def search(us, vs, best):
        for cu in us:
            for cv in vs:
                c = np.array([cu, cv])
                r = np.hypot(uv[:, 0] - c[0], uv[:, 1] - c[1])
                rmin = r.min()
                if rmin < 0.5 * expected_radius or rmin > 2.0 * expected_radius:
                    continue
                ring = r < rmin + 0.04
                ang = np.arctan2(uv[ring, 1] - c[1], uv[ring, 0] - c[0])
                sectors = len(set(np.floor((ang + math.pi) / (2 * math.pi) * 24).astype(int) % 24))
                if sectors >= 20 and (best is None or rmin > best[0]):
                    best = (rmin, c, sectors)
        return best

    v0 = -(origin @ v)  # v of the world's z = 0
    best = search(np.arange(-0.40, 0.401, 0.02), v0 + np.arange(0.90, 1.201, 0.02), None)
    if best is None:
        return None
    c0 = best[1]
    best = search(c0[0] + np.arange(-0.02, 0.0201, 0.004), c0[1] + np.arange(-0.02, 0.0201, 0.004), best)
    rmin, c, sectors = best
    # Circle fit (algebraic) to the rim cells: within 25 mm of the empty circle.
    r = np.hypot(uv[:, 0] - c[0], uv[:, 1] - c[1])
    rim = uv[r < rmin + 0.025]
    A = np.stack([2 * rim[:, 0], 2 * rim[:, 1], np.ones(len(rim))], axis=1)
    sol, *_ = np.linalg.lstsq(A, (rim ** 2).sum(axis=1), rcond=None)
    cc = sol[:2]
    radius = math.sqrt(max(0.0, sol[2] + cc @ cc))
    if np.hypot(*(cc - c)) > 0.03:  # a poor fit: keep the empty circle's centre
        cc, radius = c, rmin
    centre = origin + cc[0] * u + cc[1] * v
    return {"normal": n, "centre": centre, "radius": radius, "sectors_seen": sectors, "wall_cells": len(wall), "u": u,
            "v": v}


def insertion_goal(cells, standoff=0.10):
    """tool0 goal (position, quaternion x y z w, hole) in the cells' frame: on the hole's axis, the probe's end
    @p standoff before the plate seen behind the hole (or 0.36 m behind the wall face when no plate is seen), tool0 x
    along the wall's normal, z up."""
    hole = find_hole(cells)
    if hole is None:
        return None
    n, c = hole["normal"], hole["centre"]
    rel = cells - c
    along = rel @ n
    side = np.linalg.norm(rel - np.outer(along, n), axis=1)
    behind = along[(along > 0.1) & (along < 0.8) & (side < 0.05)]
    plate = float(np.percentile(behind, 5)) if len(behind) >= 5 else PLATE_FACE_X - WALL_FRONT_X
    position = c + n * (plate - standoff - TOOL_TO_PROBE_END)
    hole["plate_distance"] = plate
    return position, quaternion(axis_frame(n)), hole


def axis_frame(n):
    """Rotation (3 x 3) of a tool0 that looks along the unit vector @p n (its x), z as near world up as x allows."""
    z = np.array([0.0, 0.0, 1.0]) - n[2] * n
    z /= np.linalg.norm(z)
    return np.stack([n, np.cross(z, n), z], axis=1)


def quaternion(R):
    """Rotation matrix -> (x, y, z, w)."""
    w = math.sqrt(max(0.0, 1.0 + R[0, 0] + R[1, 1] + R[2, 2])) / 2.0
    x = math.copysign(math.sqrt(max(0.0, 1.0 + R[0, 0] - R[1, 1] - R[2, 2])) / 2.0, R[2, 1] - R[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1.0 - R[0, 0] + R[1, 1] - R[2, 2])) / 2.0, R[0, 2] - R[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1.0 - R[0, 0] - R[1, 1] + R[2, 2])) / 2.0, R[1, 0] - R[0, 1])
    return (x, y, z, w)


def rim_coverage(cells_true, sectors=24, band=0.03, face_tolerance=0.015):
    """Occupied cells (already in the TRUE odom frame) on the wall face around the hole of plate_behind_wall:
    cells within face_tolerance of the front face (or inside the wall) and band beyond the rim radius, counted
    per angular sector around the hole's axis.  Returns the list of counts."""
    p = cells_true
    on_face = (p[:, 0] > WALL_FRONT_X - face_tolerance) & (p[:, 0] < WALL_FRONT_X + 0.02 + face_tolerance)
    dy, dz = p[:, 1] - HOLE_CENTRE[1], p[:, 2] - HOLE_CENTRE[2]
    r = np.hypot(dy, dz)
    ring = on_face & (r > HOLE_RADIUS - 0.005) & (r < HOLE_RADIUS + band)
    ang = np.arctan2(dz[ring], dy[ring])
    idx = np.floor((ang + math.pi) / (2 * math.pi) * sectors).astype(int) % sectors
    counts = [0] * sectors
    for i in idx:
        counts[i] += 1
    return counts


def isometry(transform):
    """geometry_msgs/Transform -> 4 x 4."""
    t, q = transform.translation, transform.rotation
    x, y, z, w = q.x, q.y, q.z, q.w
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = [t.x, t.y, t.z]
    return T

