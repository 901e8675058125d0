use super::*;

#[test]
fn the_median_of_an_odd_and_an_even_count() {
    assert_eq!(median(&[]), None);
    assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
    assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
}

fn record(extra: &str) -> String {
    format!(
        "{{\"v\":3,\"time\":\"2026-12-13T17:00:03Z\",\"asked\":\"2026-12-13T17:00:00Z\",\
         \"human\":\"operator\",\"trial\":0,\"episode\":0,\"step\":0,\"state\":\"d\",\
         \"state_id\":0,\"action\":\"west\",\"features\":{{}},{extra}}}"
    )
}

#[test]
fn takeovers_are_counted_by_choice_and_as_questions() {
    let dir = tempfile::tempdir().unwrap();
    let takeover = |choice: &str| {
        record(&format!(
            "\"kind\":\"takeover\",\"level\":\"none\",\"takeover\":{choice},\
             \"led_to\":\"e\""
        ))
        .replace("\"v\":3", "\"v\":4")
    };
    let lines = [
        takeover("\"handle_it\""),
        takeover("{\"act\":\"west\"}"),
        takeover("{\"act\":\"south\"}"),
        takeover("{\"act\":\"south\"}"),
    ];
    std::fs::write(dir.path().join("feedback.jsonl"), lines.join("\n")).unwrap();
    let r = SessionReport::load(dir.path()).unwrap();
    assert_eq!((r.episodes[0].takeovers, r.episodes[0].questions()), (4, 4));
    // `west` is the agent's planned action in every record.
    assert_eq!(r.takeovers[HANDLE_IT], (1, 0));
    assert_eq!(r.takeovers["`west`"], (1, 1));
    assert_eq!(r.takeovers["`south`"], (2, 0));
    let md = r.to_markdown();
    for expected in [
        "| choice        | takeovers | the agent's plan |",
        "| `south`       | 2         | 0                |",
        "| handle it (τ) | 1         | 0                |",
    ] {
        assert!(md.contains(expected), "no {expected:?} in\n{md}");
    }
}

#[test]
fn a_log_is_summarised_per_episode_level_and_kappa_change() {
    let dir = tempfile::tempdir().unwrap();
    let lines = [
        record("\"kind\":\"permission\",\"level\":\"supervised\",\"granted\":true"),
        record("\"kind\":\"signal\",\"level\":\"supervised\",\"signal\":\"none\""),
        record(
            "\"kind\":\"signal\",\"level\":\"supervised\",\"signal\":\"none\",\
             \"timeout\":true",
        ),
        record("\"kind\":\"signal\",\"level\":\"supervised\",\"signal\":\"override\"")
            .replace("17:00:03Z", "17:00:01Z"),
        record("\"kind\":\"withdrawal\",\"level\":\"supervised\",\"withdrawn\":true")
            .replace("\"episode\":0", "\"episode\":1"),
    ];
    std::fs::write(dir.path().join("feedback.jsonl"), lines.join("\n")).unwrap();
    let r = SessionReport::load(dir.path()).unwrap();
    assert_eq!(r.episodes.len(), 2);
    let first = &r.episodes[0];
    assert_eq!(
        (
            first.questions(),
            first.signals,
            first.timeouts,
            first.permissions
        ),
        (4, 3, 1, 1)
    );
    // The timeout is not a response time.
    assert_eq!(first.response_s, vec![3.0, 3.0, 1.0]);
    assert_eq!(r.signals["supervised"]["none"], 2);
    assert_eq!(r.signals["supervised"]["override"], 1);
    assert_eq!(
        r.kappa_events
            .iter()
            .map(|e| (e.line, e.granted))
            .collect::<Vec<_>>(),
        vec![(1, true), (5, false)]
    );
    assert_eq!(r.final_kappa, None);
    let md = r.to_markdown();
    assert!(md.contains("| all     | -     | 5         |"), "{md}");
    assert!(
        md.contains("| 5    | 2       | 1    | d     | west   | −supervised |"),
        "{md}"
    );
}

#[test]
fn a_bad_log_line_or_session_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("feedback.jsonl");
    std::fs::write(
        &log,
        format!(
            "{}\n{{oops\n",
            record("\"kind\":\"signal\",\"level\":\"verified\",\"signal\":\"approve\"")
        ),
    )
    .unwrap();
    let e = SessionReport::load(dir.path()).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("{}:2: not a feedback record", log.display())),
        "{e}"
    );
    std::fs::write(&log, "").unwrap();
    let session = dir.path().join("session.json");
    std::fs::write(&session, "{\n  \"task\": 3,\n").unwrap();
    let e = SessionReport::load(dir.path()).unwrap_err().to_string();
    assert!(e.starts_with(&format!("{}:3:", session.display())), "{e}");
    std::fs::write(&session, "{\"task\": \"d → a\", \"human\": \"operator\"}").unwrap();
    let e = SessionReport::load(dir.path()).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: field `episodes`: missing or not a list",
            session.display()
        )
    );
    let e = SessionReport::load(&dir.path().join("nowhere"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("feedback.jsonl"), "{e}");
}
