//! The robot a command audits: a tree file (YAML or JSON) or a URDF with joint values.

use std::path::PathBuf;

use anyhow::Context as _;
use frame_audit::check::{self, Tolerances};
use frame_audit::spec::{self, FileFinding, FileFormat, JointValues, TreeFile, urdf};
use frame_audit::tree::FrameTree;

/// The input flags every command takes.
#[derive(Debug, Clone, clap::Args)]
pub struct InputArgs {
    /// A tree file (.yaml, .yml, .json) or a URDF (.urdf).
    pub file: PathBuf,
    /// The file's format when its extension does not say.
    #[arg(long, value_parser = ["yaml", "json", "urdf"])]
    pub format: Option<String>,
    /// URDF joint values: a YAML or JSON map `name: value` (radians or metres). A joint not
    /// given is at 0, or at its limit nearest 0 when 0 is outside its limits.
    #[arg(long, value_name = "FILE")]
    pub joints: Option<PathBuf>,
    /// A URDF joint value, `NAME=VALUE` (radians or metres); repeatable, wins over --joints.
    #[arg(long = "joint", value_name = "NAME=VALUE")]
    pub joint: Vec<String>,
}

/// A robot ready to audit.
pub struct Loaded {
    /// The file's name as given.
    pub name: String,
    /// The file's content (a URDF's joints as edges).
    pub file: TreeFile,
    /// What reading the file noticed (joint limits, declared conventions are checked
    /// later).
    pub findings: Vec<FileFinding>,
    /// The tree it describes (every edge and sample it accepted).
    pub tree: FrameTree,
    /// What the tree refused (a non-rigid matrix, a repeated stamp): `check` reports these
    /// as findings, the other commands refuse the input.
    pub refused: Vec<spec::SpecError>,
}

impl Loaded {
    /// The newest stamp of any dynamic edge of the file.
    pub fn newest_dynamic_stamp(&self) -> Option<frame_audit::Stamp> {
        self.file
            .edges
            .iter()
            .filter(|e| !e.is_static)
            .filter_map(|e| e.stamp_range())
            .map(|(_, newest)| newest)
            .max()
    }
}

impl InputArgs {
    /// Reads and validates the input; anything the tree refuses is bad input.
    pub fn load(&self) -> anyhow::Result<Loaded> {
        let mut loaded = self.load_lenient()?;
        if loaded.refused.is_empty() {
            Ok(loaded)
        } else {
            Err(loaded.refused.swap_remove(0).into())
        }
    }

    /// Reads and validates the input, keeping what the tree refuses.
    pub fn load_lenient(&self) -> anyhow::Result<Loaded> {
        let name = self.file.display().to_string();
        let kind = match &self.format {
            Some(format) => format.clone(),
            None => self
                .file
                .extension()
                .and_then(|e| e.to_str())
                .unwrap_or("")
                .to_ascii_lowercase(),
        };
        let (file, findings) = if kind == "urdf" {
            let mut values = match &self.joints {
                Some(path) => spec::read_joint_values(path)?,
                None => JointValues::default(),
            };
            for assignment in &self.joint {
                values.set_assignment(assignment)?;
            }
            let robot = urdf::read_urdf_path(&self.file, &values)?;
            (robot.file, robot.findings)
        } else {
            if self.joints.is_some() || !self.joint.is_empty() {
                anyhow::bail!("{name}: --joints and --joint apply to a URDF input only");
            }
            let format = FileFormat::from_name(&name, &kind)
                .with_context(|| "name the format with --format yaml|json|urdf".to_owned())?;
            (spec::read_path_as(&self.file, format)?, Vec::new())
        };
        let (tree, refused) = spec::to_tree_lenient(&file, &name);
        Ok(Loaded {
            name,
            file,
            findings,
            tree,
            refused,
        })
    }
}

/// The robot's scale, its world frames and the tolerances, for the commands that judge
/// edges (`check`, `bag`). The file is read first; the flags then win over it.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ToleranceArgs {
    /// The robot's size, metres: an edge between two of its own frames longer than this is
    /// named as a probable unit mistake (default 2 m).
    #[arg(long, value_name = "METRES", allow_hyphen_values = true)]
    pub robot_extent: Option<f64>,
    /// A frame the robot moves in, whose edges may be any length (repeatable); added to
    /// the default world frames map, odom, earth and world.
    #[arg(long = "world-frame", value_name = "FRAME")]
    pub world_frames: Vec<String>,
    /// A tolerances file (YAML or JSON) naming the fields to change, e.g.
    /// `max_age_ns: 50000000`; the others keep their defaults (as `replay --tolerances`).
    #[arg(long, value_name = "FILE")]
    pub tolerances: Option<PathBuf>,
}

impl ToleranceArgs {
    /// The tolerances: the defaults, the file's fields, then the flags.
    pub fn tolerances(&self) -> anyhow::Result<Tolerances> {
        let mut tolerances = match &self.tolerances {
            Some(path) => check::read_tolerances(path, &Tolerances::default())?,
            None => Tolerances::default(),
        };
        if let Some(extent) = self.robot_extent {
            if !(extent.is_finite() && extent > 0.0) {
                anyhow::bail!("--robot-extent {extent}: expected a positive number of metres");
            }
            tolerances.robot_extent_m = extent;
        }
        for frame in &self.world_frames {
            if frame.trim().is_empty() {
                anyhow::bail!("--world-frame: expected a frame name");
            }
            if !tolerances.is_world_frame(frame) {
                tolerances.world_frames.push(frame.clone());
            }
        }
        Ok(tolerances)
    }
}
