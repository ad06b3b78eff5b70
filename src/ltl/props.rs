//! The one rule for the propositions of a specification (a formula's, a HOA automaton's
//! APs, `--automaton` and `--phi-automaton` alike) on every kind of model: each must be
//! a label name of the model (`Smdp::label_names`); one that is not is a
//! located error that lists the model's labels and suggests the closest name (edit
//! distance). docs/models.md, "Propositions".

use crate::diag::{Diagnostic, Span};

/// How many label names an error lists before it says how many more there are.
const LISTED: usize = 12;

/// The label of `labels` closest to `name` by edit distance (optimal string alignment:
/// insertions, deletions, substitutions and swaps of neighbours), if it is close enough to
/// be a likely misspelling: at most a third of the longer name's characters differ
/// (at least one), or the names differ only in case. Ties go to the first in `labels`.
pub fn closest<'a>(name: &str, labels: &'a [String]) -> Option<&'a str> {
    let folded = name.to_lowercase();
    if let Some(l) = labels.iter().find(|l| l.to_lowercase() == folded) {
        return Some(l);
    }
    let mut best: Option<(usize, &str)> = None;
    for l in labels {
        let d = strsim::osa_distance(name, l);
        let longer = name.chars().count().max(l.chars().count());
        if d <= (longer / 3).max(1) && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, l));
        }
    }
    best.map(|(_, l)| l)
}

/// The model's labels as an error lists them: quoted, at most [`LISTED`], then how
/// many more; `none (the model has no labels)` when there are none.
fn listed(labels: &[String]) -> Vec<String> {
    if labels.is_empty() {
        return vec!["none (the model has no labels)".into()];
    }
    let mut out: Vec<String> = labels
        .iter()
        .take(LISTED)
        .map(|l| format!("\"{l}\""))
        .collect();
    if labels.len() > LISTED {
        out.push(format!("… ({} more)", labels.len() - LISTED));
    }
    out
}

/// The error for proposition `ap` at `span` of `source` (named `source_name`), which
/// is not among `labels`, the label names of the model: the message, the
/// labels as what was expected, and a hint naming the closest label, or `extra`
/// (what else the model kind accepts, e.g. a PRISM expression) when none is close.
pub fn unknown_proposition(
    source_name: &str,
    source: &str,
    span: Span,
    ap: &str,
    labels: &[String],
    extra: Option<&str>,
) -> Diagnostic {
    let hint = match (closest(ap, labels), extra) {
        (Some(c), _) => format!("did you mean \"{c}\"?"),
        (None, Some(e)) => e.to_string(),
        (None, None) => "a specification's propositions must be label names of the model".into(),
    };
    Diagnostic::new(
        source_name,
        source,
        span,
        format!("proposition \"{ap}\" is not a label of the model"),
    )
    .expected(listed(labels))
    .hint(hint)
}

/// The first proposition of `aps` (located by `spans`, parallel to it) that is not in
/// `labels`, as [`unknown_proposition`]'s error; `None` when all are labels.
pub fn check_propositions(
    source_name: &str,
    source: &str,
    aps: &[String],
    spans: &[Span],
    labels: &[String],
) -> Option<Diagnostic> {
    let (i, ap) = aps
        .iter()
        .enumerate()
        .find(|(_, ap)| labels.binary_search(ap).is_err())?;
    let span = spans.get(i).copied().unwrap_or(Span::new(0, source.len()));
    Some(unknown_proposition(
        source_name,
        source,
        span,
        ap,
        labels,
        None,
    ))
}

#[cfg(test)]
mod tests {
    use super::closest;

    fn names(xs: &[&str]) -> Vec<String> {
        xs.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn closest_is_a_near_spelling_or_none() {
        let l = names(&["a", "c", "goal", "trap"]);
        assert_eq!(closest("gaol", &l), Some("goal"));
        assert_eq!(closest("GOAL", &l), Some("goal"));
        assert_eq!(closest("b", &l), Some("a"));
        assert_eq!(closest("crash", &l), None);
        assert_eq!(closest("x", &names(&[])), None);
    }
}
