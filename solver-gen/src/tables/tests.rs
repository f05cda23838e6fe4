use super::*;
use Column::{Balanced, Classes, Points, L};

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Column {
    Points,
    L,
    Balanced,
    Classes,
}

/// Every expected disagreement with SM Tables 4–5, as `(prior, M, column, published, ours)`
/// (`Points` uses 0 for an empty N). docs/enumeration.md gives the evidence for each.
const EXPECTED: &[(&str, usize, Column, u64, u64)] = &[
    // Exact rank over F_p: 3396 classes (every one confirmed distinct by VF2 on line graphs).
    ("fguvs", 3, Classes, 3313, 3396),
    // The tables count the single over-determined system; we count C(12, 11) square subsystems
    // (one class, all minimal).
    ("11000", 3, Balanced, 1, 12),
    // k = 3 and M = 2: no minimal problem (the row's own N and solution count say ∞).
    ("f1u0s", 2, Balanced, 1, 0),
    ("f1u0s", 2, Classes, 1, 0),
    // f1uvs has k = 4 unknown intrinsics, so L = 5 − k = 1 as in every other k = 4 row.
    ("f1uvs", 2, L, 2, 1),
    ("f1uvs", 3, L, 2, 1),
    // 11uv* has k = 2, so M = 2 needs N = 7 (the row's finite count 48 needs an N).
    ("11uv*", 2, Points, 0, 7),
    // M = 2: the tables report the full system as 1 balanced system in 1 class; we count the
    // C(E, n) square subsystems and the classes of the minimal ones.
    ("1g0v0", 2, Balanced, 1, 54264),
    ("1g0v0", 2, Classes, 1, 26),
    ("1g00s", 2, Balanced, 1, 54264),
    ("1g00s", 2, Classes, 1, 26),
    ("1g000", 2, Balanced, 1, 455),
    ("1g000", 2, Classes, 1, 4),
    ("11uv0", 2, Balanced, 1, 54264),
    ("11uv0", 2, Classes, 1, 26),
    ("11u0s", 2, Balanced, 1, 54264),
    ("11u0s", 2, Classes, 1, 26),
    ("fg000", 2, Balanced, 1, 54264),
    ("fg000", 2, Classes, 1, 26),
    ("11u00", 2, Balanced, 1, 455),
    ("11u00", 2, Classes, 1, 4),
    ("110vs", 2, Balanced, 1, 54264),
    ("110vs", 2, Classes, 1, 26),
    ("110v0", 2, Balanced, 1, 455),
    ("110v0", 2, Classes, 1, 4),
    ("1100s", 2, Balanced, 1, 455),
    ("1100s", 2, Classes, 1, 4),
    ("f1u00", 2, Balanced, 1, 54264),
    ("f1u00", 2, Classes, 1, 26),
    ("11000", 2, Balanced, 1, 10),
    ("f10v0", 2, Balanced, 1, 54264),
    ("f10v0", 2, Classes, 1, 26),
    ("f100s", 2, Balanced, 1, 54264),
    ("f100s", 2, Classes, 1, 26),
    ("f1000", 2, Balanced, 1, 455),
    ("f1000", 2, Classes, 1, 4),
    ("ffu00", 2, Balanced, 1, 54264),
    ("ffu00", 2, Classes, 1, 26),
    ("ff0v0", 2, Balanced, 1, 54264),
    ("ff0v0", 2, Classes, 1, 26),
    ("ff00s", 2, Balanced, 1, 54264),
    ("ff00s", 2, Classes, 1, 26),
    ("1gu00", 2, Balanced, 1, 54264),
    ("1gu00", 2, Classes, 1, 26),
    ("ff000", 2, Balanced, 1, 455),
    ("ff000", 2, Classes, 1, 4),
];

fn disagreements(published: &[Published], ours: &[Row]) -> Vec<(String, usize, Column, u64, u64)> {
    let mut out = Vec::new();
    for (p, r) in published.iter().zip(ours) {
        assert_eq!((p.prior, p.views), (r.prior, r.views));
        let mut check = |column, published: Option<u64>, ours: u64| {
            if let Some(published) = published {
                if published != ours {
                    out.push((p.prior.to_string(), p.views, column, published, ours));
                }
            }
        };
        check(
            Points,
            Some(p.points.unwrap_or(0) as u64),
            r.points.unwrap_or(0) as u64,
        );
        check(L, Some(p.l as u64), r.l as u64);
        check(Balanced, p.balanced, r.balanced);
        check(Classes, p.classes.map(|c| c as u64), r.classes as u64);
    }
    out.sort();
    out
}

#[test]
fn published_tables_parse() {
    let rows = published().unwrap();
    assert_eq!(rows.len(), 100);
    assert_eq!(rows.iter().filter(|r| r.table == 4).count(), 80);
    assert!(rows[..80]
        .iter()
        .all(|r| r.balanced.is_some() && r.classes.is_some()));
    assert!(rows[80..]
        .iter()
        .all(|r| r.balanced.is_none() && r.classes.is_none()));
    assert_eq!(rows[2].prior.to_string(), "fguvs");
    assert_eq!(
        (rows[2].balanced, rows[2].classes),
        (Some(5_852_925), Some(3313))
    );
}

/// Every row of SM Tables 4 and 5 (fguvs included: the orbit enumeration takes about a second),
/// against the published `N`, `L`, `balanced` and `classes`.
#[test]
fn every_row_matches_the_tables_up_to_the_documented_disagreements() {
    let published = published().unwrap();
    let ours = enumerate_rows(&published).unwrap();
    let mut expected: Vec<(String, usize, Column, u64, u64)> = EXPECTED
        .iter()
        .map(|&(p, m, c, a, b)| (p.to_string(), m, c, a, b))
        .collect();
    expected.sort();
    assert_eq!(disagreements(&published, &ours), expected);
    // Internal consistency of every row: minimal ≤ balanced = C(equations, unknowns).
    for r in &ours {
        assert!(r.minimal <= r.balanced);
        assert_eq!(r.classes == 0, r.minimal == 0);
    }
}

#[test]
fn csv_and_markdown_have_the_same_rows() {
    let rows = vec![
        row("fguv0".parse().unwrap(), 3).unwrap(),
        row("fguv0".parse().unwrap(), 2).unwrap(),
    ];
    let csv = csv(&rows);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines,
        [
            HEADER,
            "fguv0,3,5,1,18,20,190,100,3",
            "fguv0,2,,1,0,0,0,0,0"
        ]
    );
    let md = markdown(&rows);
    assert_eq!(md.lines().count(), 4);
    assert!(md.contains("| fguv0 | 3 | 5 | 1 | 18 | 20 | 190 | 100 | 3 |"));
    assert!(md.contains("| fguv0 | 2 |  | 1 | 0 | 0 | 0 | 0 | 0 |"));
}

/// The published Table 4 agrees with `Prior::consistent_data`: every row whose classes must
/// share one solution set has one count (min = max), and every row with several classes and
/// one count has consistent data (docs/tables/README.md §Two views).
#[test]
fn published_rows_with_one_count_are_the_rows_with_consistent_data() {
    let mut consistent = 0;
    for r in published()
        .unwrap()
        .iter()
        .filter(|r| r.table == 4 && r.min.is_some())
    {
        let shared = r.prior.consistent_data(r.views).unwrap() == Some(true);
        let one_count = r.min == r.max;
        let name = format!("{} M = {}", r.prior, r.views);
        if shared {
            consistent += 1;
            assert!(
                one_count,
                "{name}: consistent data, but {:?} to {:?}",
                r.min, r.max
            );
        } else if r.classes.is_some_and(|c| c > 1) {
            assert!(
                !one_count,
                "{name}: several classes with one count, data not consistent"
            );
        }
    }
    assert_eq!(consistent, 32);
}
