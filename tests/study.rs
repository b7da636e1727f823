//! `sphfluid study --quick` end to end: every case of the grid runs, its CSV, report and Pareto
//! plots are written, and the dam break's front never passes Ritter's bound.

use std::path::Path;
use std::process::Command;

fn png_size(path: &Path) -> (u32, u32) {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let reader = png::Decoder::new(file).read_info().unwrap();
    (reader.info().width, reader.info().height)
}

#[test]
fn the_quick_study_writes_its_tables_and_plots() {
    let out = std::env::temp_dir().join(format!("sphfluid-study-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = Command::new(env!("CARGO_BIN_EXE_sphfluid"))
        .args(["study", "--quick", "--no-stability", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );

    let cases = sph_study::grid(sph_study::Extent::Quick);
    let mut reader = csv::Reader::from_path(out.join("study.csv")).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), cases.len());
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (benchmark, ritter) = (column("benchmark"), column("front_past_ritter"));
    let (memory, cost) = (column("peak_memory_bytes"), column("wall_per_simulated_s"));
    for row in &rows {
        assert_eq!(row.len(), header.len(), "{row:?}");
        assert!(row[memory].parse::<u64>().unwrap() > 0, "{row:?}");
        assert!(row[cost].parse::<f64>().unwrap() > 0.0, "{row:?}");
        if &row[benchmark] == "dam_break" {
            let past: f64 = row[ritter].parse().unwrap();
            assert!(past <= 0.0, "the front passed Ritter's bound: {row:?}");
        }
    }
    // Every case but the drops' is expected to measure all its metrics.
    let failed: Vec<_> = rows
        .iter()
        .filter(|r| !r[r.len() - 1].is_empty() && &r[benchmark] != "droplet")
        .collect();
    assert!(failed.is_empty(), "{failed:?}");

    let report = std::fs::read_to_string(out.join("study.md")).unwrap();
    assert!(report.contains("## For a given budget, the most accurate setting"));
    for metric in sph_study::Metric::ALL.into_iter().filter(|m| m.is_traded()) {
        let plot = out.join(format!("pareto_{}.png", metric.name()));
        assert_eq!(png_size(&plot), (900, 600), "{}", plot.display());
        assert!(report.contains(&format!("pareto_{}.png", metric.name())));
    }
    let json = std::fs::read_to_string(out.join("study.json")).unwrap();
    let outcomes: Vec<sph_study::Outcome> = serde_json::from_str(&json).unwrap();
    assert_eq!(outcomes.len(), cases.len());
    let _ = std::fs::remove_dir_all(&out);
}

/// `--benchmark` runs that benchmark's cases only, named as the study's files name it; an
/// unknown name is refused with the list of names.
#[test]
fn the_study_runs_only_the_benchmark_it_is_given() {
    let out = std::env::temp_dir().join(format!("sphfluid-study-one-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = Command::new(env!("CARGO_BIN_EXE_sphfluid"))
        .args([
            "study",
            "--quick",
            "--no-stability",
            "--benchmark",
            "hydrostatic",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let expected = sph_study::grid(sph_study::Extent::Quick)
        .iter()
        .filter(|c| c.benchmark == sph_study::Benchmark::Hydrostatic)
        .count();
    let mut reader = csv::Reader::from_path(out.join("study.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), expected);
    assert!(rows.iter().all(|r| &r[1] == "hydrostatic"), "{rows:?}");
    assert!(!out.join("pareto_front_rms.png").exists());
    let _ = std::fs::remove_dir_all(&out);

    let bogus = Command::new(env!("CARGO_BIN_EXE_sphfluid"))
        .args(["study", "--benchmark", "dam-break"])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&bogus.stderr);
    assert!(!bogus.status.success());
    assert!(
        said.contains("dam_break") && said.contains("cube_to_sphere"),
        "{said}"
    );
}
