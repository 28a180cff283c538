//! Which frame names may be one frame renamed: a leading `/` (tf2 strips one), a namespace
//! (`robot1/camera_link`), or a few edits (`colour` and `color`).

/// The name without leading `/`s.
pub(super) fn without_slash(name: &str) -> &str {
    name.trim_start_matches('/')
}

/// The name's last `/`-separated part: `robot1/camera_link` is `camera_link`.
fn without_namespace(name: &str) -> &str {
    let name = without_slash(name);
    name.rsplit('/').next().unwrap_or(name)
}

/// Levenshtein distance on characters, giving up (returning `limit + 1`) once every path
/// is beyond `limit`.
fn edits(a: &str, b: &str, limit: usize) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    if a.len().abs_diff(b.len()) > limit {
        return limit + 1;
    }
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    let mut current = vec![0; b.len() + 1];
    for (i, ca) in a.iter().enumerate() {
        current[0] = i + 1;
        let mut row_min = current[0];
        for (j, cb) in b.iter().enumerate() {
            let substitution = previous[j] + usize::from(ca != cb);
            current[j + 1] = substitution.min(previous[j + 1] + 1).min(current[j] + 1);
            row_min = row_min.min(current[j + 1]);
        }
        if row_min > limit {
            return limit + 1;
        }
        std::mem::swap(&mut previous, &mut current);
    }
    previous[b.len()]
}

/// How far apart two names are as a rename, smaller is closer: 0 for the same name up to
/// `/`s, 1 for the same name in another namespace, 2 + edits for a small spelling change;
/// `None` when they are not close. A short name needs a short edit: `base` and `bias` are
/// two frames, not one renamed (at most one edit per four characters).
pub(super) fn rename_distance(a: &str, b: &str, max_edits: usize) -> Option<usize> {
    if without_slash(a) == without_slash(b) {
        return Some(0);
    }
    let (short_a, short_b) = (without_namespace(a), without_namespace(b));
    if short_a == short_b {
        return Some(1);
    }
    let limit = max_edits.min(short_a.chars().count().min(short_b.chars().count()) / 4);
    if limit == 0 {
        return None;
    }
    let n = edits(short_a, short_b, limit);
    (n <= limit).then_some(2 + n)
}

#[cfg(test)]
mod tests {
    use super::rename_distance;

    #[test]
    fn a_slash_a_namespace_and_a_spelling_are_renames() {
        assert_eq!(rename_distance("/base_link", "base_link", 2), Some(0));
        assert_eq!(
            rename_distance("robot1/camera_link", "camera_link", 2),
            Some(1)
        );
        assert_eq!(
            rename_distance(
                "camera_colour_optical_frame",
                "camera_color_optical_frame",
                2
            ),
            Some(3)
        );
    }

    #[test]
    fn different_frames_are_not_renames() {
        assert_eq!(rename_distance("laser", "lidar", 2), None);
        assert_eq!(rename_distance("base", "bias", 2), None);
        assert_eq!(rename_distance("left_wheel", "right_wheel", 2), None);
        assert_eq!(
            rename_distance(
                "camera_color_optical_frame",
                "camera_depth_optical_frame",
                2
            ),
            None
        );
        assert_eq!(rename_distance("link_1", "link_2", 0), None);
    }
}
