"""Serial chains: batched FK and Jacobian over 100,000 Puma configurations (DH and the same
chain as general placements, and a UR5 read from its URDF), and IK on 100 reachable
full-pose targets, against Pinocchio, the Robotics Toolbox and ikpy (each peer when it is
installed). Goals (issue 12): FK 3x and the Jacobian 2x faster than a Pinocchio loop, one IK
call for a Puma pose under 40 us."""

from __future__ import annotations

import numpy as np
from common import best_of, median_each, table, us

import leglab
from leglab.chain import forward_kinematics, inverse_kinematics, jacobian, random_configuration
from leglab.spatial import rotation_log

N = 100_000


def _rtb(chain):
    import roboticstoolbox as rtb

    links = [
        rtb.RevoluteDH(d=chain.d[i], a=chain.a[i], alpha=chain.alpha[i], offset=chain.offset[i], qlim=chain.qlim[i])
        for i in range(chain.n)
    ]
    return rtb.DHRobot(links, name=chain.name)


def _ikpy(chain):
    from ikpy.chain import Chain
    from ikpy.link import OriginLink, URDFLink
    from scipy.spatial.transform import Rotation

    from leglab.spatial import rot_x, rot_z, transform

    links = [OriginLink()]
    place = chain.base
    for i in range(chain.n):
        C = (
            transform(rot_z(chain.theta[i] + chain.offset[i]), [0, 0, 0])
            @ transform(np.eye(3), [chain.a[i] * 0, 0, chain.d[i]])
            @ transform(np.eye(3), [chain.a[i], 0, 0])
            @ transform(rot_x(chain.alpha[i]), [0, 0, 0])
        )
        links.append(
            URDFLink(
                name=f"j{i + 1}",
                origin_translation=place[:3, 3],
                origin_orientation=Rotation.from_matrix(place[:3, :3]).as_euler("xyz"),
                rotation=[0, 0, 1],
                bounds=tuple(chain.qlim[i]),
            )
        )
        place = C
    place = place @ chain.tool
    links.append(
        URDFLink(
            name="tool",
            origin_translation=place[:3, 3],
            origin_orientation=Rotation.from_matrix(place[:3, :3]).as_euler("xyz"),
            joint_type="fixed",
        )
    )
    mask = [False] + [True] * chain.n + [False]
    return Chain(links, active_links_mask=mask)


def _errors(chain, q, targets):
    T = forward_kinematics(chain, q)
    pos = np.linalg.norm(T[..., :3, 3] - targets[..., :3, 3], axis=-1)
    ang = np.linalg.norm(rotation_log(T[..., :3, :3] @ np.swapaxes(targets[..., :3, :3], -1, -2)), axis=-1)
    inside = np.all((q >= chain.qlim[:, 0] - 1e-9) & (q <= chain.qlim[:, 1] + 1e-9), axis=-1)
    return pos, ang, inside


def _have(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is not None


def _ur5_path():
    import sys
    from pathlib import Path

    p = Path(sys.prefix) / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / "site-packages"
    p = p / "cmeel.prefix" / "share" / "example-robot-data" / "robots" / "ur_description" / "urdf" / "ur5_robot.urdf"
    return p if p.is_file() else None


def _fk_jac_rows(label, chain, pm, fid, q, repeat):
    import pinocchio as pin

    data = pm.createData()

    def pin_fk():
        for qi in q:
            pin.framesForwardKinematics(pm, data, qi)
            _ = data.oMf[fid].homogeneous

    def pin_jac():
        for qi in q:
            pin.computeFrameJacobian(pm, data, qi, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)

    n = q.shape[0]
    t_fk = best_of(lambda: forward_kinematics(chain, q), repeat)
    t_jac = best_of(lambda: jacobian(chain, q), repeat)
    t_pin_fk = best_of(pin_fk, repeat)
    t_pin_jac = best_of(pin_jac, repeat)
    return [
        [f"FK {label}", "leglab batched", us(t_fk / n), "1.0", f"{t_pin_fk / t_fk:.1f}x (goal 3x)"],
        [f"FK {label}", "Pinocchio loop", us(t_pin_fk / n), f"{t_pin_fk / t_fk:.1f}x slower", ""],
        [f"Jacobian {label}", "leglab batched", us(t_jac / n), "1.0", f"{t_pin_jac / t_jac:.1f}x (goal 2x)"],
        [f"Jacobian {label}", "Pinocchio loop", us(t_pin_jac / n), f"{t_pin_jac / t_jac:.1f}x slower", ""],
    ]


def main() -> None:
    import pinocchio as pin

    from leglab.chain import to_general
    from tests.oracles import to_pinocchio

    puma = leglab.load("puma560")
    rng = np.random.default_rng(0)
    q = random_configuration(puma, (N,), rng)
    pm, fid = to_pinocchio(puma)
    rows = _fk_jac_rows("Puma DH", puma, pm, fid, q, 3)
    rows += _fk_jac_rows("Puma general", to_general(puma), pm, fid, q, 3)[::2]
    ur5_file = _ur5_path()
    if ur5_file is not None:
        from leglab.io.urdf import load_urdf

        ur5 = load_urdf(ur5_file)
        pm5 = pin.buildModelFromUrdf(str(ur5_file))
        q5 = random_configuration(ur5, (N,), np.random.default_rng(2))
        rows += _fk_jac_rows("UR5 (URDF)", ur5, pm5, pm5.getFrameId(ur5.tool_name), q5, 3)
    if _have("roboticstoolbox"):
        robot = _rtb(puma)
        t_fk = best_of(lambda: forward_kinematics(puma, q))
        t_rtb_fk = best_of(lambda: robot.fkine(q), 1)
        rows.append(["FK Puma DH", "RTB fkine(array)", us(t_rtb_fk / N), f"{t_rtb_fk / t_fk:.1f}x slower", ""])
    table(f"{N:,} configurations: time per configuration (Pinocchio: best of 3 loops, like leglab)",
          ["what", "who", "time", "ratio", "leglab's lead"], rows)

    # IK: 100 random reachable full poses
    qt = random_configuration(puma, (100,), np.random.default_rng(1))
    targets = forward_kinematics(puma, qt)
    t_batch = best_of(lambda: inverse_kinematics(puma, targets), 1)
    res = inverse_kinematics(puma, targets)
    t_single, sols = median_each(lambda T: inverse_kinematics(puma, T).q, list(targets))
    q_ours = np.array(sols)
    runs = [("leglab, one call per target (goal < 40 us)", t_single, q_ours),
            ("leglab, one batched call / 100", t_batch / 100, res.q)]
    if _have("roboticstoolbox"):
        robot = _rtb(puma)
        t_rtb, rtb_sols = median_each(lambda T: robot.ik_LM(T, slimit=100, tol=1e-12), list(targets))
        runs.append(("RTB ik_LM (C++)", t_rtb, np.array([s.q for s in rtb_sols])))
    if _have("ikpy"):
        ikc = _ikpy(puma)

        def ikpy_one(T):
            x0 = np.zeros(puma.n + 2)
            x0[1:-1] = 0.5 * (puma.qlim[:, 0] + puma.qlim[:, 1])
            return ikc.inverse_kinematics(T[:3, 3], T[:3, :3], orientation_mode="all", initial_position=x0)[1:-1]

        t_ikpy, ikpy_sols = median_each(ikpy_one, list(targets))
        runs.append(("ikpy", t_ikpy, np.array(ikpy_sols)))
    rows = []
    for who, t, qq in runs:
        pos, ang, inside = _errors(puma, qq, targets)
        s9 = np.mean((pos < 1e-9) & (ang < 1e-9) & inside) * 100
        s6 = np.mean((pos < 1e-6) & (ang < 1e-6) & inside) * 100
        rows.append([who, us(t), f"{t / t_single:.2f}", f"{s9:.0f}%", f"{s6:.0f}%"])
    missing = [m for m in ("roboticstoolbox", "ikpy") if not _have(m)]
    note = f" ({', '.join(missing)} not installed)" if missing else ""
    table(
        "Puma 560 IK, 100 random reachable full poses (success: FK of the answer within tol, within limits)" + note,
        ["who", "median time", "time / leglab", "success 1e-9", "success 1e-6"],
        rows,
    )


if __name__ == "__main__":
    main()
