//! `frame-audit lookup`: one lookup like tf2_echo, time travel, or many lookups from a
//! JSON-lines file.

use std::io::{BufRead, Write};
use std::path::PathBuf;

use anyhow::Context as _;
use frame_audit::Transform;
use frame_audit::check::Tolerances;
use frame_audit::tree::{FrameTree, LookupTime, TreeError};
use serde::Deserialize;

use super::parse_time;
use crate::answer::{self, ChainHop};
use crate::input::{InputArgs, Loaded, ToleranceArgs};
use crate::output::{Outcome, Output, Status};
use crate::recording;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    input: InputArgs,
    /// The frame the answer maps into (`A` of `A_from_B`).
    #[arg(long, required_unless_present = "queries")]
    target: Option<String>,
    /// The frame the answer maps from (`B` of `A_from_B`).
    #[arg(long, required_unless_present = "queries")]
    source: Option<String>,
    /// When: `latest` (tf2's latest common time), seconds (`1.5`) or nanoseconds
    /// (`1500000000ns`).
    #[arg(long, default_value = "latest", value_parser = parse_time)]
    at: LookupTime,
    /// Time travel: the time the target side is evaluated at.
    #[arg(long, value_parser = parse_time, requires = "fixed")]
    target_time: Option<LookupTime>,
    /// Time travel: the time the source side is evaluated at.
    #[arg(long, value_parser = parse_time, requires = "fixed")]
    source_time: Option<LookupTime>,
    /// Time travel: the frame that does not move between the two times (`odom`, `map`).
    #[arg(long)]
    fixed: Option<String>,
    /// Answer every lookup of this JSON-lines file, one answer per line, in order.
    #[arg(long, value_name = "FILE.jsonl", conflicts_with_all = ["target", "source"])]
    queries: Option<PathBuf>,
    #[command(flatten)]
    judged: ToleranceArgs,
}

/// One line of a queries file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Query {
    target: String,
    source: String,
    #[serde(default)]
    at: Option<When>,
    #[serde(default)]
    target_at: Option<When>,
    #[serde(default)]
    source_at: Option<When>,
    #[serde(default)]
    fixed: Option<String>,
}

impl Query {
    /// The target side's time and the source side's (the same time without `fixed`).
    fn times(&self) -> Result<(LookupTime, LookupTime), String> {
        match (&self.fixed, &self.at) {
            (Some(_), Some(_)) => Err("give target_at and source_at with fixed, not at".to_owned()),
            (Some(_), None) => when(&self.target_at).and_then(|t| Ok((t, when(&self.source_at)?))),
            (None, _) if self.target_at.is_some() || self.source_at.is_some() => {
                Err("target_at and source_at need a fixed frame".to_owned())
            }
            (None, _) => when(&self.at).map(|t| (t, t)),
        }
    }
}

/// `"latest"` or integer nanoseconds.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum When {
    Nanoseconds(i64),
    Word(String),
}

impl When {
    fn time(&self) -> Result<LookupTime, String> {
        match self {
            When::Nanoseconds(ns) => Ok(LookupTime::At(frame_audit::Stamp::from_nanos(*ns))),
            When::Word(word) if word == "latest" => Ok(LookupTime::Latest),
            When::Word(word) => Err(format!(
                "time {word:?}: expected \"latest\" or integer nanoseconds"
            )),
        }
    }
}

fn when(value: &Option<When>) -> Result<LookupTime, String> {
    value.as_ref().map_or(Ok(LookupTime::Latest), When::time)
}

/// A lookup to answer, plain or through a fixed frame.
struct Request<'a> {
    target: &'a str,
    source: &'a str,
    target_at: LookupTime,
    source_at: LookupTime,
    fixed: Option<&'a str>,
}

/// A lookup's answer: the transform, its hops for printing, and its factors in composition
/// order (`chain[0]` maps into the target) for the checks.
struct Answered {
    transform: Transform,
    hops: Vec<ChainHop>,
    chain: Vec<Transform>,
}

impl Request<'_> {
    fn answer(&self, tree: &FrameTree) -> Result<Answered, TreeError> {
        match self.fixed {
            None => {
                let trace = tree.lookup_traced(self.target, self.source, self.target_at)?;
                Ok(Answered {
                    hops: answer::chain_of(&trace),
                    chain: trace.chain(),
                    transform: trace.transform,
                })
            }
            Some(fixed) => {
                let transform = tree.lookup_at_times(
                    self.target,
                    self.target_at,
                    self.source,
                    self.source_at,
                    fixed,
                )?;
                // The chain: source up to the fixed frame at the source time, then the fixed
                // frame to the target at the target time.
                let source_side = tree.lookup_traced(fixed, self.source, self.source_at)?;
                let target_side = tree.lookup_traced(self.target, fixed, self.target_at)?;
                let mut hops = answer::chain_of(&source_side);
                hops.extend(answer::chain_of(&target_side));
                let mut chain = target_side.chain();
                chain.extend(source_side.chain());
                Ok(Answered {
                    transform,
                    hops,
                    chain,
                })
            }
        }
    }

    /// The findings on the answer's chain, judged as the recording judges the same lookup.
    /// Time travel mixes two times on purpose: its stamps are not checked for age.
    fn findings(
        &self,
        answered: &Answered,
        loaded: &Loaded,
        tolerances: &Tolerances,
    ) -> Vec<answer::FindingRow> {
        let query = self.fixed.is_none().then(|| {
            answer::check_time(
                self.target_at,
                answered.transform.stamp(),
                loaded.newest_dynamic_stamp(),
            )
        });
        let mut findings = answer::file_findings(&loaded.findings, &answered.hops);
        findings.extend(answer::chain_findings(&answered.chain, query, tolerances));
        findings
    }
}

fn query_answer(tree: &FrameTree, line: &str) -> (String, bool) {
    let query: Query = match serde_json::from_str(line) {
        Ok(query) => query,
        Err(e) => return (answer::error_json("invalid_input", &e.to_string()), false),
    };
    let (target_at, source_at) = match query.times() {
        Ok(times) => times,
        Err(message) => return (answer::error_json("invalid_input", &message), false),
    };
    let request = Request {
        target: &query.target,
        source: &query.source,
        target_at,
        source_at,
        fixed: query.fixed.as_deref(),
    };
    match request.answer(tree) {
        Ok(answered) => (answer::short_answer(&answered.transform), true),
        Err(e) => (
            answer::error_json(answer::error_kind(&e), &e.to_string()),
            false,
        ),
    }
}

impl Args {
    pub fn run(self, out: &Output) -> Outcome {
        let loaded = self.input.load()?;
        let tolerances = self.judged.tolerances()?;
        let recorder = recording::open_judged(out, &loaded, &tolerances)?;
        let status = match &self.queries {
            Some(path) => answer_queries(&loaded.tree, path, out, &recorder)?,
            None => self.answer_one(&loaded, &tolerances, out, &recorder)?,
        };
        recording::finish(&recorder, out)?;
        Ok(status)
    }

    fn answer_one(
        &self,
        loaded: &Loaded,
        tolerances: &Tolerances,
        out: &Output,
        recorder: &recording::Recorder,
    ) -> anyhow::Result<Status> {
        let (target, source) = match (&self.target, &self.source) {
            (Some(target), Some(source)) => (target.as_str(), source.as_str()),
            _ => anyhow::bail!("give --target and --source, or --queries FILE"),
        };
        let request = Request {
            target,
            source,
            target_at: self.target_time.unwrap_or(self.at),
            source_at: self.source_time.unwrap_or(self.at),
            fixed: self.fixed.as_deref(),
        };
        let tree = &loaded.tree;
        match request.fixed {
            None => recording::lookup(recorder, tree, target, source, request.target_at),
            Some(fixed) => recording::lookup_at_times(
                recorder,
                tree,
                (target, request.target_at),
                (source, request.source_at),
                fixed,
            ),
        }
        match request.answer(tree) {
            Ok(answered) => {
                let findings = request.findings(&answered, loaded, tolerances);
                if out.json {
                    println!(
                        "{}",
                        answer::full_answer(&answered.transform, &answered.hops, &findings)
                    );
                } else {
                    print_answer(out, &answered.transform, &answered.hops, &request);
                    answer::print_findings(out, &findings);
                }
                Ok(Status::Clean)
            }
            Err(e) => {
                answer::print_tree_error(out, "lookup failed", &e);
                Ok(Status::Findings)
            }
        }
    }
}

fn answer_queries(
    tree: &FrameTree,
    path: &PathBuf,
    out: &Output,
    recorder: &recording::Recorder,
) -> anyhow::Result<Status> {
    let file =
        std::fs::File::open(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let lines: Vec<String> = std::io::BufReader::new(file)
        .lines()
        .collect::<Result<_, _>>()
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let bar = out.progress_bar(lines.len(), "lookups");
    let stdout = std::io::stdout();
    let mut stdout = std::io::BufWriter::new(stdout.lock());
    let mut all_ok = true;
    for line in lines.iter().filter(|l| !l.trim().is_empty()) {
        let (answer, ok) = query_answer(tree, line);
        all_ok &= ok;
        if recorder.is_enabled()
            && let Ok(query) = serde_json::from_str::<Query>(line)
            && let Ok((target_at, source_at)) = query.times()
        {
            let (target, source) = (query.target.as_str(), query.source.as_str());
            match &query.fixed {
                None => recording::lookup(recorder, tree, target, source, target_at),
                Some(fixed) => recording::lookup_at_times(
                    recorder,
                    tree,
                    (target, target_at),
                    (source, source_at),
                    fixed,
                ),
            }
        }
        writeln!(stdout, "{answer}")?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    stdout.flush()?;
    Ok(if all_ok {
        Status::Clean
    } else {
        Status::Findings
    })
}

fn list(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|v| format!("{v:.6}")).collect();
    format!("[{}]", items.join(", "))
}

fn print_answer(out: &Output, transform: &Transform, chain: &[ChainHop], request: &Request<'_>) {
    let t = transform.translation_m();
    let q = transform.quat_xyzw().unwrap_or([0.0, 0.0, 0.0, 1.0]);
    let rpy = transform.rpy().unwrap_or([0.0; 3]);
    let name = format!("{}_from_{}", request.target, request.source);
    let when = match (request.fixed, request.target_at) {
        (Some(fixed), _) => format!(
            "target side at {}, source side at {}, through {fixed}",
            describe(request.target_at),
            describe(request.source_at)
        ),
        (None, LookupTime::Latest) => format!("latest common time {}", transform.stamp()),
        (None, LookupTime::At(stamp)) => format!("time {stamp}"),
    };
    println!("{} at {when}", out.bold(&name));
    println!("- Translation: {} m", list(&[t.x, t.y, t.z]));
    println!("- Rotation: in Quaternion (xyzw) {}", list(&q));
    println!("            in RPY (radian) {}", list(&rpy));
    println!(
        "            in RPY (degree) {}",
        list(&rpy.map(f64::to_degrees))
    );
    println!("- Matrix:");
    for row in answer::matrix_m(transform) {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:>10.6}")).collect();
        println!("  {}", cells.join(" "));
    }
    println!("- Chain ({} hops, source first):", chain.len());
    for (i, hop) in chain.iter().enumerate() {
        let applied = match hop.direction {
            "up" => format!("{} -> {}", hop.child, hop.parent),
            _ => format!("{} -> {}", hop.parent, hop.child),
        };
        let samples = match (hop.samples, hop.between_ns, hop.factor) {
            ("interpolated", Some([a, b]), Some(f)) => format!(
                "interpolated {} .. {} at {f:.3}",
                frame_audit::Stamp::from_nanos(a),
                frame_audit::Stamp::from_nanos(b)
            ),
            (kind, _, _) => kind.to_owned(),
        };
        println!(
            "  {}. {applied}  edge {} -> {} [{}, {}, {}] {samples}",
            i + 1,
            hop.parent,
            hop.child,
            hop.unit,
            if hop.is_static { "static" } else { "dynamic" },
            hop.authority.as_deref().unwrap_or("unknown authority"),
        );
    }
}

fn describe(at: LookupTime) -> String {
    match at {
        LookupTime::Latest => "latest".to_owned(),
        LookupTime::At(stamp) => stamp.to_string(),
    }
}
