"""Reference link poses for the test URDFs, computed by yourdfpy (an independent URDF
forward-kinematics implementation, PyPI `yourdfpy`).

    python3 -m venv /work/venvs/urdf && /work/venvs/urdf/bin/pip install yourdfpy
    /work/venvs/urdf/bin/python tests/data/urdf/make_reference.py

Writes tests/data/urdf/reference.json: for each URDF and each joint configuration (all
zero, and the committed joints file), the 4x4 pose `root_from_link` of every link.
"""

import json
import pathlib

import numpy as np
import yourdfpy

HERE = pathlib.Path(__file__).resolve().parent


def read_joints(path: pathlib.Path) -> dict:
    if path.suffix == ".json":
        return json.loads(path.read_text())
    values = {}
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, value = line.split(":", 1)
            values[name.strip()] = float(value)
    return values


def poses(urdf_path: pathlib.Path, joints: dict) -> dict:
    robot = yourdfpy.URDF.load(str(urdf_path), load_meshes=False, build_scene_graph=True)
    config = {name: 0.0 for name in robot.actuated_joint_names}
    config.update(joints)
    robot.update_cfg(config)
    root = robot.base_link
    return {
        "root": root,
        "links": {
            link: np.asarray(robot.get_transform(frame_to=link, frame_from=root)).tolist()
            for link in robot.link_map
            if link != root
        },
    }


def main() -> None:
    cases = {
        "mobile_base.urdf": "mobile_base_joints.json",
        "arm.urdf": "arm_joints.yaml",
    }
    reference = {"generator": "tests/data/urdf/make_reference.py", "yourdfpy": yourdfpy.__version__}
    for urdf, joints_file in cases.items():
        joints = read_joints(HERE / joints_file)
        reference[urdf] = {
            "zero": {"joints_file": None, **poses(HERE / urdf, {})},
            "given": {"joints_file": joints_file, **poses(HERE / urdf, joints)},
        }
    (HERE / "reference.json").write_text(json.dumps(reference, indent=1) + "\n")


if __name__ == "__main__":
    main()
