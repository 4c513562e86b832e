use super::*;

#[test]
fn table2_defaults_are_valid_without_warnings() {
    let g = Gains::<2>::default();
    assert_eq!(g.validate(1000.0), Ok(vec![]));
    assert_eq!(g.get(Gain::Kr2.into()), Some(5.0));
    assert_eq!(g.get(GainId::new(Gain::Gamma, 1)), Some(15.0));
    assert_eq!(g.get(Gain::BaselineKr1.into()), Some(0.0));
    for (id, value) in g.entries() {
        assert_eq!(value, id.def().default, "{} defaults to its row", id.key());
    }
}

#[test]
fn every_entry_reaches_its_own_field_and_no_other() {
    let ids = GainId::all::<2>();
    assert_eq!(ids.len(), 16, "14 gains, two of them per joint");
    for (n, id) in ids.iter().enumerate() {
        let mut g = Gains::<2>::default();
        let def = id.def();
        let value = if def.shape == Shape::Switch {
            1.0
        } else {
            // Inside every range, and different from every default.
            0.123 + n as f64 * 1e-3
        };
        g.set(*id, value).expect("in range");
        for other in &ids {
            let expect = if other == id {
                value
            } else {
                other.def().default
            };
            assert_eq!(
                g.get(*other),
                Some(expect),
                "setting {} moved {}",
                id,
                other
            );
        }
    }
}

#[test]
fn keys_are_unique_and_parse_back() {
    let keys: Vec<String> = GainId::all::<2>().iter().map(|id| id.key()).collect();
    for id in GainId::all::<2>() {
        assert_eq!(GainId::parse::<2>(&id.key()), Some(id));
        assert_eq!(keys.iter().filter(|k| **k == id.key()).count(), 1);
    }
    assert_eq!(GainId::new(Gain::Gamma, 1).key(), "gamma2");
    assert_eq!(GainId::new(Gain::Lambda, 0).symbol(), "λ1");
    assert_eq!(GainId::from(Gain::Kr1).key(), "kr1");
    assert_eq!(Gain::from_key("kappa_s"), Some(Gain::Kappa));
    assert_eq!(GainId::parse::<2>("gamma3"), None);
}

#[test]
fn bad_values_name_the_symbol_value_and_range() {
    let mut g = Gains::<2>::default();
    let kappa = GainId::from(Gain::Kappa);
    let err = g.set(kappa, -1.0).unwrap_err();
    assert_eq!(
        err.to_string(),
        "κ = -1 s is out of range; allowed range (0, 10] s"
    );
    assert_eq!(err.id(), kappa);
    assert_eq!(g.kappa_s, 0.02, "a rejected set changes nothing");
    let err = g.set(kappa, f64::NAN).unwrap_err();
    assert_eq!(
        err.to_string(),
        "κ = NaN is not a finite number; allowed range (0, 10] s"
    );
    let err = g.set(kappa, 0.0).unwrap_err();
    assert!(
        err.to_string().starts_with("κ = 0 s is out of range"),
        "{err}"
    );
    let err = g.set(GainId::new(Gain::Gamma, 2), 1.0).unwrap_err();
    assert!(matches!(err, GainError::NoSuchElement { .. }), "{err}");
    assert!(err.to_string().contains("γ3"), "{err}");
    let err = g.set(Gain::BaselineKr1.into(), 0.5).unwrap_err();
    assert!(err.to_string().contains("0 (off) or 1 (on)"), "{err}");
}

#[test]
fn kappa_not_below_one_over_kff_warns() {
    let g = Gains::<2> {
        kappa_s: 5.0,
        k_ff: 0.5,
        ..Default::default()
    };
    let w = g.validate(1000.0).expect("valid but unwise");
    assert_eq!(w.len(), 1);
    assert_eq!(w[0].id, Gain::Kappa.into());
    assert!(w[0].message.contains("not below 1/kFF = 2 s"), "{}", w[0]);
}

#[test]
fn rate_limits_say_which_way_to_go() {
    let g = Gains::<2> {
        kappa_s: 0.0004,
        ..Default::default()
    };
    assert!(g.validate(10_000.0).is_ok());
    let err = g.validate(1000.0).unwrap_err();
    assert!(matches!(err, GainError::RateLimit { .. }), "{err}");
    assert!(
        err.to_string().contains("is too small for the 1000 Hz"),
        "{err}"
    );
    let g = Gains::<2> {
        k_ff: 100.0,
        ..Default::default()
    };
    let err = g.validate(100.0).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("kFF = 100 1/s is too large for the 100 Hz"),
        "{err}"
    );
}
