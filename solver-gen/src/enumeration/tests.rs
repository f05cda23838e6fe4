use super::*;

fn prior(name: &str) -> Prior {
    name.parse().unwrap()
}

#[test]
fn orbits_partition_the_subsystems() {
    for (name, views) in [("fguv0", 3), ("fg000", 3), ("11000", 3), ("fg000", 2)] {
        let space = Space::new(prior(name), views).unwrap();
        let group = Group::new(space.points, views);
        let orbits = space.orbits(&group);
        let total: u64 = orbits.iter().map(|o| o.size).sum();
        assert_eq!(total, space.subsets, "{name} M={views}");
        for o in &orbits {
            // Orbit–stabiliser: the orbit size divides |G|.
            assert_eq!(group.order() as u64 % o.size, 0);
            // The representative is lexicographically smallest among its images.
            for g in 0..group.order() {
                let image = group.act(g, o.dropped);
                assert!(space.kept(o.dropped) <= space.kept(image));
            }
        }
    }
}

#[test]
fn colex_ranks_are_consecutive() {
    let space = Space::new(prior("fgu00"), 3).unwrap();
    for (i, mask) in space.masks().enumerate() {
        assert_eq!(mask.count_ones() as usize, space.dropped);
        assert_eq!(space.colex_rank(mask), i as u64);
    }
}

#[test]
fn kept_lex_order_matches_sorted_lists() {
    let space = Space::new(prior("fgu00"), 3).unwrap();
    let masks: Vec<u64> = space.masks().step_by(37).collect();
    for &a in &masks {
        for &b in &masks {
            assert_eq!(kept_lex_less(a, b), space.kept(a) < space.kept(b));
        }
    }
}

#[test]
fn fguv0_worked_example() {
    // formulation.md §3: 100 of the 190 square subsystems are minimal, in 3 classes; the
    // practical solver drops d12_45, d13_45 (indices 9, 19), the canonical white-edge class.
    let e = enumerate(prior("fguv0"), 3).unwrap();
    assert_eq!((e.balanced, e.minimal, e.classes.len()), (190, 100, 3));
    let white: Vec<usize> = (0..20).filter(|&i| i != 9 && i != 19).collect();
    assert!(e.classes.iter().any(|c| c.representative_kept == white));
    let indices: Vec<usize> = e.classes.iter().map(|c| c.index).collect();
    assert_eq!(indices, vec![0, 1, 2]);
}

#[test]
fn class_counts_of_table_6() {
    // SM Table 6 lists 3, 8 and 37 classes for fguv0, fgu00, fg000.
    for (name, count) in [("fguv0", 3), ("fgu00", 8), ("fg000", 37)] {
        for param in [Parametrization::Omega, Parametrization::K] {
            assert_eq!(
                classes(prior(name), 3, param).unwrap().len(),
                count,
                "{name}"
            );
        }
    }
}

#[test]
fn orbit_method_agrees_with_pairwise_vf2() {
    let rows = [
        ("fguv0", 3),
        ("fgu00", 3),
        ("fg000", 3),
        ("11000", 3),
        ("11000", 2),
        ("1g000", 2),
    ];
    for (name, views) in rows {
        let fast = enumerate(prior(name), views).unwrap();
        let slow = baseline(prior(name), views, Parametrization::K).unwrap();
        assert_eq!(
            (fast.balanced, fast.minimal, fast.classes.len()),
            (slow.balanced, slow.minimal, slow.classes),
            "{name} M={views}"
        );
    }
}

#[test]
fn canonical_forms_name_the_class() {
    use crate::codegen::PRACTICAL_SOLVERS;
    // A representative is its own canonical form; every image of it under the group has it too.
    for (name, views) in [("fguv0", 3), ("fgu00", 3), ("fg000", 2)] {
        let p = prior(name);
        let space = Space::new(p, views).unwrap();
        let group = Group::new(space.points, views);
        for c in classes(p, views, Parametrization::Omega).unwrap() {
            assert_eq!(
                canonical_kept(p, views, &c.representative_kept).unwrap(),
                c.representative_kept
            );
            let mask = (0..space.equations)
                .filter(|e| !c.representative_kept.contains(e))
                .fold(0u64, |m, e| m | 1 << e);
            for g in (0..group.order()).step_by(7) {
                let image = space.kept(group.act(g, mask));
                assert_eq!(
                    canonical_kept(p, views, &image).unwrap(),
                    c.representative_kept
                );
            }
        }
    }
    // Every practical solver's relaxation is minimal. The SM's fguv0 one (drop d12_45, d13_45)
    // is canonical; ffuv0's (drop d12_45, d13_45, d12_35) and fguvs's are not: ffuv0's is the
    // τ-image of the canonical drop d12_45, d13_45, d13_35.
    for spec in PRACTICAL_SOLVERS {
        let form = spec.formulation().unwrap();
        let canonical = canonical_kept(form.prior(), 3, form.kept()).unwrap();
        let reps: Vec<Vec<usize>> = classes(form.prior(), 3, Parametrization::Omega)
            .unwrap()
            .into_iter()
            .map(|c| c.representative_kept)
            .collect();
        assert!(reps.contains(&canonical), "{}", spec.name);
        assert_eq!(
            canonical == form.kept(),
            spec.name == "fguv0",
            "{}",
            spec.name
        );
    }
    let ffuv0: Vec<usize> = (0..20).filter(|e| ![9, 18, 19].contains(e)).collect();
    let sm: Vec<usize> = (0..20).filter(|e| ![8, 9, 19].contains(e)).collect();
    assert_eq!(canonical_kept(prior("ffuv0"), 3, &sm).unwrap(), ffuv0);
}

#[test]
fn canonical_form_rejects_non_square_and_out_of_range_lists() {
    let fguv0 = prior("fguv0");
    assert!(matches!(
        canonical_kept(fguv0, 3, &[0, 1, 2]),
        Err(Error::NotSquare {
            kept: 3,
            unknowns: 18
        })
    ));
    let mut kept: Vec<usize> = (0..17).collect();
    kept.push(20);
    assert!(matches!(
        canonical_kept(fguv0, 3, &kept),
        Err(Error::InvalidEquation { .. })
    ));
    assert!(matches!(
        canonical_kept(fguv0, 2, &kept),
        Err(Error::NoMinimalProblem { .. })
    ));
}

#[test]
fn rows_without_points_are_errors() {
    assert!(matches!(
        enumerate(prior("fguv0"), 2),
        Err(Error::NoMinimalProblem { .. })
    ));
}

/// Burnside's lemma counts the orbits of `d`-subsets independently of the visited-bitset walk:
/// `#orbits = (1/|G|) Σ_g Fix(g)`, `Fix(g)` = coefficient of `x^d` in `Π_cycles (1 + x^len)`.
fn burnside(group: &Group, equations: usize, d: usize) -> u64 {
    let mut total = 0;
    for g in 0..group.order() {
        let mut seen = 0u64;
        let mut poly = vec![0u64; d + 1];
        poly[0] = 1;
        for start in 0..equations {
            if seen & (1 << start) != 0 {
                continue;
            }
            let (mut len, mut e) = (0, start);
            while seen & (1 << e) == 0 {
                seen |= 1 << e;
                len += 1;
                e = group.act(g, 1 << e).trailing_zeros() as usize;
            }
            for k in (len..=d).rev() {
                poly[k] += poly[k - len];
            }
        }
        total += poly[d];
    }
    total / group.order() as u64
}

#[test]
fn orbit_counts_match_burnside() {
    for (name, views) in [("fguvs", 3), ("fg000", 3), ("fg000", 2), ("11000", 3)] {
        let space = Space::new(prior(name), views).unwrap();
        let group = Group::new(space.points, views);
        assert_eq!(
            space.orbits(&group).len() as u64,
            burnside(&group, space.equations, space.dropped),
            "{name} M={views}"
        );
    }
}

/// Random fguvs subsystems, tested directly at fresh random points, are minimal exactly when
/// their orbit's canonical representative is a class (group invariance + canonicalisation).
#[test]
fn fguvs_random_subsystems_fall_in_their_class() {
    use rand::{Rng, SeedableRng};
    let fguvs = prior("fguvs");
    let space = Space::new(fguvs, 3).unwrap();
    let group = Group::new(space.points, 3);
    let classes = classes(fguvs, 3, Parametrization::Omega).unwrap();
    assert_eq!(classes.len(), 3396);
    let reps: std::collections::HashSet<&[usize]> = classes
        .iter()
        .map(|c| c.representative_kept.as_slice())
        .collect();
    let test = RankTest::new(fguvs, 3, Parametrization::K, 12345).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(99);
    let (mut minimal, samples) = (0, 400);
    for _ in 0..samples {
        let mut mask = 0u64;
        while mask.count_ones() < 8 {
            mask |= 1 << rng.gen_range(0..30);
        }
        let canonical = (0..group.order())
            .map(|g| group.act(g, mask))
            .min_by_key(|&m| space.kept(m))
            .unwrap();
        let is_minimal = test.is_minimal(&space.kept(mask));
        minimal += usize::from(is_minimal);
        assert_eq!(is_minimal, reps.contains(space.kept(canonical).as_slice()));
    }
    // 4149855 / 5852925 ≈ 71 % are minimal; both outcomes must be exercised.
    assert!(minimal > 0 && minimal < samples);
}

/// The conditioning evidence of docs/enumeration.md: at one random *real* pair, the reciprocal
/// condition number `σ_min/σ_max` of every fguvs class representative, against that of the
/// non-minimal orbits. Prints the spread; asserts only that the exact verdict separates them.
/// Run: `cargo test --release -p solver-gen fguvs_float_conditioning -- --ignored --nocapture`.
#[test]
#[ignore]
fn fguvs_float_conditioning() {
    use rand::SeedableRng;
    let fguvs = prior("fguvs");
    let form = crate::formulation::Formulation::full(fguvs, 3, Parametrization::K).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let pair: crate::synthetic::Pair<f64> = crate::synthetic::pair(&form, &mut rng);
    let (e, n) = (form.total_equations(), form.nvars());
    let mut f = vec![0.0; e];
    let mut jac = vec![0.0; e * n];
    form.evaluate(&pair.x, &pair.p, &mut f, Some(&mut jac), None);
    let reciprocal_condition = |kept: &[usize]| {
        let m = nalgebra::DMatrix::from_fn(n, n, |r, c| jac[kept[r] * n + c]);
        let s = m.singular_values();
        s.min() / s.max()
    };
    let space = Space::new(fguvs, 3).unwrap();
    let test = RankTest::new(fguvs, 3, Parametrization::K, 1).unwrap();
    let (mut minimal, mut other): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    for orbit in space.orbits(&Group::new(6, 3)) {
        let kept = space.kept(orbit.dropped);
        let r = reciprocal_condition(&kept);
        if test.is_minimal(&kept) {
            minimal.push(r);
        } else {
            other.push(r);
        }
    }
    minimal.sort_by(f64::total_cmp);
    other.sort_by(f64::total_cmp);
    eprintln!(
        "{} minimal classes: min {:.1e}, 83rd smallest {:.1e}, median {:.1e}, max {:.1e}; \
         {} non-minimal orbits: max {:.1e}",
        minimal.len(),
        minimal[0],
        minimal[82],
        minimal[minimal.len() / 2],
        minimal[minimal.len() - 1],
        other.len(),
        other[other.len() - 1]
    );
    assert!(other[other.len() - 1] < minimal[0]);
}
