//! Any bytes as a URDF (and as joint assignments): a typed error or a tree file, never a
//! panic.

use frame_audit::spec::{self, JointValues, urdf};

pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut values = JointValues::default();
    // The last line, if it looks like one, doubles as a `--joint` assignment.
    if let Some(line) = text.lines().last() {
        let _ = values.set_assignment(line);
    }
    for joint_values in [JointValues::default(), values] {
        if let Ok(robot) = urdf::read_urdf_str("fuzz.urdf", text, &joint_values) {
            let _ = spec::to_tree_lenient(&robot.file, "fuzz.urdf");
        }
    }
}
