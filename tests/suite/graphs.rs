//! Graphs: the spec and its error messages, the CSV series against the
//! schemes, the PNG and SVG figures, and an end-to-end `report` run.

use std::path::Path;

use crate::util::*;
use mocap_interp::adaptive::Budget;
use mocap_interp::candidate::Candidate;
use mocap_interp::pipeline::{Interpolations, make_graphs};
use mocap_interp::plot::{GRAPH_SIZE, INPUT_COLOUR, candidate_colour};
use mocap_interp::reuse::Reuse;
use mocap_interp::rotation::{euler_angle_between, nearest_equivalent_euler};
use mocap_interp::schedule::Schedule;
use mocap_interp::spec::{AnalysisCase, Spec};
use mocap_interp::{Scheme, interpolate};

const DANCE: &str = "[[motion]]\nname = \"dance\"\nskeleton = \"131-dance.asf.gz\"\nmotion = \"131_04-dance.amc.gz\"\n";

fn graph(fields: &str) -> String {
    format!("{DANCE}\n[[graph]]\n{fields}\n")
}

const GRAPH1: &str = "name = \"g\"\nmotion = \"dance\"\njoint = \"lfemur\"\naxis = \"x\"\nframes = [600, 800]\nn = 20\nschemes = [\"linear-euler\", \"bezier-euler\"]";

fn spec_error(text: &str) -> String {
    Spec::parse(Path::new("spec.toml"), text, Some(&data_dir()))
        .map(|_| String::from("(no error)"))
        .unwrap_or_else(|error| error.to_string())
}

/// Checks each spec's error text (the data folder's path written `DATA`),
/// reporting every mismatch at once.
fn assert_spec_errors(cases: &[(String, &str)]) {
    let data = data_dir().display().to_string();
    let mismatches: Vec<String> = cases
        .iter()
        .filter_map(|(text, expected)| {
            let actual = spec_error(text).replace(&data, "DATA");
            (actual != *expected)
                .then(|| format!("for spec:\n{text}\nexpected: {expected}\n  actual: {actual}"))
        })
        .collect();
    assert!(mismatches.is_empty(), "{}", mismatches.join("\n\n"));
}

#[test]
fn the_shipped_spec_holds_the_assignments_four_graphs() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("report.toml");
    let spec = Spec::load(&path, Some(&data_dir())).unwrap();
    let names: Vec<&str> = spec
        .graphs
        .iter()
        .map(|graph| graph.name.as_str())
        .collect();
    assert_eq!(
        names,
        ["graph1", "graph2", "graph3", "graph4", "graph1-adaptive"]
    );
    let expected = [
        (
            "lfemur",
            0,
            600..=800,
            [Scheme::LinearEuler, Scheme::BezierEuler],
        ),
        ("lfemur", 0, 600..=800, [Scheme::Slerp, Scheme::BezierSlerp]),
        ("root", 2, 200..=500, [Scheme::LinearEuler, Scheme::Slerp]),
        (
            "root",
            2,
            200..=500,
            [Scheme::BezierEuler, Scheme::BezierSlerp],
        ),
    ];
    for (graph, (joint, axis, frames, schemes)) in spec.graphs.iter().zip(expected) {
        let motion = &spec.motions[graph.motion];
        assert!(motion.motion_path.ends_with("131_04-dance.amc.gz"));
        assert_eq!(motion.skeleton.bone(graph.joint).name, joint);
        assert_eq!(graph.axis.index(), axis);
        assert_eq!(graph.frames, frames);
        assert_eq!(graph.schedule, Schedule::Uniform(20));
        assert_eq!(graph.schemes, schemes.map(Candidate::Scheme));
    }
    // And graph 1's joint on adaptive keys: as many (52) as N = 20 gives.
    let adaptive = &spec.graphs[4];
    assert_eq!(adaptive.schedule, Schedule::Adaptive(Budget::Keys(52)));
    assert_eq!(
        (adaptive.joint, adaptive.frames.clone()),
        (spec.graphs[0].joint, 600..=800)
    );
}

#[test]
fn spec_errors_give_line_column_and_what_was_expected() {
    let cases: Vec<(String, &str)> = vec![
        (
            graph(&GRAPH1.replace("joint =", "joints =")),
            "spec.toml:9:1: unknown field `joints`, expected one of `name`, `motion`, `joint`, `axis`, `frames`, `n`, `keys`, `max_error`, `schemes`, `title`",
        ),
        (
            format!("dta = \"data\"\n{DANCE}"),
            "spec.toml:1:1: unknown field `dta`, expected one of `data`, `motion`, `graph`, `video`, `analysis`, `keyframe_study`",
        ),
        (
            graph(&GRAPH1.replace("\"lfemur\"", "\"lfemurr\"")),
            "spec.toml:9:9: unknown joint 'lfemurr' in DATA/131-dance.asf.gz (joints: root, lhipjoint, lfemur, ltibia, lfoot, ltoes, rhipjoint, rfemur, rtibia, rfoot, rtoes, lowerback, upperback, thorax, lowerneck, upperneck, head, lclavicle, lhumerus, lradius, lwrist, lhand, lfingers, lthumb, rclavicle, rhumerus, rradius, rwrist, rhand, rfingers, rthumb)",
        ),
        (
            graph(
                &GRAPH1
                    .replace("\"lfemur\"", "\"ltibia\"")
                    .replace("\"x\"", "\"y\""),
            ),
            "spec.toml:10:8: joint 'ltibia' has no ry dof in DATA/131-dance.asf.gz (its dofs: rx)",
        ),
        (
            graph(&GRAPH1.replace("\"lfemur\"", "\"lhipjoint\"")),
            "spec.toml:10:8: joint 'lhipjoint' has no rx dof in DATA/131-dance.asf.gz (its dofs: it has none)",
        ),
        (
            graph(&GRAPH1.replace("\"x\"", "\"w\"")),
            "spec.toml:10:8: unknown variant `w`, expected one of `x`, `y`, `z`",
        ),
        (
            graph(&GRAPH1.replace("[600, 800]", "[600, 1086]")),
            "spec.toml:11:10: frame range [600, 1086] is outside motion 'dance' (frames 0 to 1085, 0-based)",
        ),
        (
            graph(&GRAPH1.replace("[600, 800]", "[800, 600]")),
            "spec.toml:11:10: frame range [800, 600] runs backwards",
        ),
        (
            graph(&GRAPH1.replace("[600, 800]", "[600]")),
            "spec.toml:11:10: frames must be two numbers [first, last], found 1 number(s)",
        ),
        (
            graph(&GRAPH1.replace("n = 20", "n = -1")),
            "spec.toml:12:5: invalid value: integer `-1`, expected usize",
        ),
        (
            graph(&GRAPH1.replace("n = 20", "n = 1085")),
            "spec.toml:12:5: n = 1085 leaves only keyframe 0 in 1086 frames, so nothing is interpolated (n must be below 1085)",
        ),
        (
            graph(&GRAPH1.replace("\"bezier-euler\"", "\"bezier_euler\"")),
            "spec.toml:13:28: unknown scheme 'bezier_euler' (expected linear-euler, bezier-euler, slerp, bezier-slerp or squad)",
        ),
        (
            graph(&GRAPH1.replace("\"bezier-euler\"", "\"linear-euler\"")),
            "spec.toml:13:28: scheme 'linear-euler' is listed twice",
        ),
        (
            graph(&GRAPH1.replace("[\"linear-euler\", \"bezier-euler\"]", "[]")),
            "spec.toml:13:11: schemes lists no scheme (linear-euler, bezier-euler, slerp, bezier-slerp or squad)",
        ),
        (
            graph(&GRAPH1.replace("motion = \"dance\"", "motion = \"dancing\"")),
            "spec.toml:8:10: unknown motion 'dancing' (declared: dance)",
        ),
        (
            graph(&GRAPH1.replace("name = \"g\"", "name = \"../g\"")),
            "spec.toml:7:8: graph name '../g' must be letters, digits, '-', '_' or '.', and not start with '.' (it names files)",
        ),
        (
            format!("{}\n[[graph]]\n{GRAPH1}\n", graph(GRAPH1)),
            "spec.toml:16:8: graph 'g' is declared twice",
        ),
        (
            graph(&GRAPH1.replace("n = 20\n", "")),
            "spec.toml:6:1: a graph needs n (frames dropped between keyframes), keys (adaptive keys) or max_error (adaptive keys within that many cm)",
        ),
        (
            DANCE.replace("131_04-dance.amc.gz", "131_05-dance.amc"),
            "spec.toml:4:10: no such file: DATA/131_05-dance.amc (data folder DATA)",
        ),
        (
            "[[graph]\n".to_string(),
            "spec.toml:1:9: unclosed array table, expected `]`",
        ),
    ];
    assert_spec_errors(&cases);
}

#[test]
fn a_malformed_data_file_is_reported_through_the_spec() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tiny.asf"), TINY_ASF).unwrap();
    std::fs::write(
        dir.path().join("tiny.amc"),
        ":DEGREES\n1\nroot 0 0 0 0 0 0\narm 1 2\n",
    )
    .unwrap();
    let text = "[[motion]]\nname = \"tiny\"\nskeleton = \"tiny.asf\"\nmotion = \"tiny.amc\"\n";
    let error = Spec::parse(Path::new("spec.toml"), text, Some(dir.path()))
        .unwrap_err()
        .to_string();
    assert!(
        error.starts_with("spec.toml:4:10: in the file this names: "),
        "{error}"
    );
    assert!(
        error.ends_with("tiny.amc:4: bone 'arm' needs 3 values, found 2"),
        "{error}"
    );
}

fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|line| {
            line.split(',')
                .map(|field| field.parse::<f64>().unwrap())
                .collect()
        })
        .collect();
    (header, rows)
}

/// The shipped spec's graphs, drawn once for every test that reads them:
/// the folder they are in (under the target's scratch folder, as a static
/// is never dropped), the spec, and the interpolations drawn (their keys:
/// an adaptive selection is not made again).
struct ShippedGraphs {
    dir: tempfile::TempDir,
    spec: Spec,
    drawn: Interpolations,
}

fn shipped_graphs() -> &'static ShippedGraphs {
    static SHIPPED: std::sync::OnceLock<ShippedGraphs> = std::sync::OnceLock::new();
    SHIPPED.get_or_init(|| {
        let dir = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("report.toml");
        let spec = Spec::load(&path, Some(&data_dir())).unwrap();
        let reuse = Reuse::disabled();
        let drawn = Interpolations::for_cases(&spec, &spec.graph_cases(), &reuse).unwrap();
        make_graphs(&spec, &drawn, dir.path(), &reuse).unwrap();
        ShippedGraphs { dir, spec, drawn }
    })
}

#[test]
fn csv_series_equal_the_schemes_values_at_every_frame() {
    let ShippedGraphs { dir, spec, drawn } = shipped_graphs();
    for graph in &spec.graphs {
        let input = &spec.motions[graph.motion].motion;
        let text =
            std::fs::read_to_string(dir.path().join(format!("graphs/{}.csv", graph.name))).unwrap();
        let (header, rows) = parse_csv(&text);
        let mut expected_header = vec!["frame".to_string(), "input".to_string()];
        expected_header.extend(graph.schemes.iter().map(|scheme| scheme.name().to_string()));
        assert_eq!(header, expected_header);
        assert_eq!(rows.len(), graph.frames.clone().count());
        // Each scheme on its own keys (adaptive keys differ by scheme; the
        // ones the graph was drawn with), interpolated here.
        let results: Vec<_> = graph
            .schemes
            .iter()
            .map(|candidate| {
                let scheme = candidate.scheme().expect("the shipped graphs show schemes");
                let case = AnalysisCase {
                    motion: graph.motion,
                    scheme: candidate.clone(),
                    schedule: graph.schedule,
                };
                interpolate(input, &drawn.get(&case).keys, scheme)
            })
            .collect();
        let axis = graph.axis.index();
        for (row, frame) in rows.iter().zip(graph.frames.clone()) {
            assert_eq!(row[0], frame as f64);
            let input_triple = input.pose(frame).rotation(graph.joint);
            assert_eq!(
                row[1], input_triple[axis],
                "{} frame {frame}: the input column is the parsed AMC",
                graph.name
            );
            for (column, (scheme, result)) in graph.schemes.iter().zip(&results).enumerate() {
                let triple = result.pose(frame).rotation(graph.joint);
                let expected = if scheme.shows_nearest_equivalent() {
                    nearest_equivalent_euler(triple, input_triple)[axis]
                } else {
                    triple[axis]
                };
                assert_eq!(
                    row[2 + column],
                    expected,
                    "{} {scheme} frame {frame}",
                    graph.name
                );
                // Whatever the plotted triple, it is the scheme's rotation.
                let shown = nearest_equivalent_euler(triple, input_triple);
                assert!(euler_angle_between(shown, triple) < 1e-9);
            }
        }
    }
    // The hand-checked values of the independent reference at dance frame 700.
    let (_, rows) =
        parse_csv(&std::fs::read_to_string(dir.path().join("graphs/graph2.csv")).unwrap());
    let row = rows.iter().find(|row| row[0] == 700.0).unwrap();
    assert!(
        (row[2] - -44.46864353749197).abs() < 1e-9 && (row[3] - -47.41515299653116).abs() < 1e-9
    );
}

fn has_colour(image: &image::RgbImage, colour: plotters::style::RGBColor) -> usize {
    image
        .pixels()
        .filter(|pixel| pixel.0 == [colour.0, colour.1, colour.2])
        .count()
}

#[test]
fn pngs_decode_at_size_with_every_curve_and_text() {
    let ShippedGraphs { dir, spec, .. } = shipped_graphs();
    for graph in &spec.graphs {
        let png = image::open(dir.path().join(format!("graphs/{}.png", graph.name)))
            .unwrap()
            .to_rgb8();
        assert_eq!(png.dimensions(), GRAPH_SIZE);
        assert!(
            has_colour(&png, INPUT_COLOUR) > 1000,
            "{}: input curve",
            graph.name
        );
        for scheme in &graph.schemes {
            assert!(
                has_colour(&png, candidate_colour(scheme)) > 500,
                "{} {scheme} curve",
                graph.name
            );
        }
        // The title is drawn: dark text pixels in the top band.
        let title_pixels = (0..GRAPH_SIZE.0)
            .flat_map(|x| (0..50).map(move |y| (x, y)))
            .filter(|&(x, y)| png.get_pixel(x, y).0.iter().all(|&channel| channel < 100))
            .count();
        assert!(
            title_pixels > 2000,
            "{}: title text rendered ({title_pixels} pixels)",
            graph.name
        );
    }
}

#[test]
fn svgs_parse_and_hold_three_series_and_the_title() {
    let ShippedGraphs { dir, spec, .. } = shipped_graphs();
    for graph in &spec.graphs {
        let text =
            std::fs::read_to_string(dir.path().join(format!("graphs/{}.svg", graph.name))).unwrap();
        let document = roxmltree::Document::parse(&text).unwrap();
        let colours: Vec<String> = std::iter::once(INPUT_COLOUR)
            .chain(graph.schemes.iter().map(candidate_colour))
            .map(|colour| format!("#{:02X}{:02X}{:02X}", colour.0, colour.1, colour.2))
            .collect();
        let frame_count = graph.frames.clone().count();
        for colour in &colours {
            let series = document
                .descendants()
                .filter(|node| {
                    node.has_tag_name("polyline")
                        && node.attribute("stroke") == Some(colour.as_str())
                })
                .filter(|node| {
                    node.attribute("points")
                        .unwrap_or("")
                        .split_whitespace()
                        .count()
                        == frame_count
                })
                .count();
            assert_eq!(
                series, 1,
                "{}: one {colour} series of {frame_count} points",
                graph.name
            );
        }
        let texts: String = document
            .descendants()
            .filter(|node| node.has_tag_name("text"))
            .filter_map(|node| node.text())
            .collect();
        assert!(texts.contains("rotation about"), "{}", graph.name);
        assert!(texts.contains("input") && texts.contains("keyframe"));
    }
}

#[test]
fn report_command_writes_a_small_spec_end_to_end() {
    let run = ReportRun::new(&format!(
        "{RUN_MOTION}\n\
         [[graph]]\nname = \"run-rfemur\"\nmotion = \"run\"\njoint = \"rfemur\"\naxis = \"z\"\nframes = [10, 60]\nn = 7\n\
         schemes = [\"slerp\", \"bezier-euler\", \"bezier-slerp\"]\ntitle = \"Running: right femur\"\n"
    ))
    .only("graphs");
    let output = run.run();
    let out = run.out();
    for extension in ["png", "svg", "csv"] {
        let path = out.join(format!("graphs/run-rfemur.{extension}"));
        assert!(
            std::fs::metadata(&path).unwrap().len() > 100,
            "{}",
            path.display()
        );
    }
    let (header, rows) = parse_csv(&run.read("graphs/run-rfemur.csv"));
    assert_eq!(
        header,
        ["frame", "input", "slerp", "bezier-euler", "bezier-slerp"]
    );
    assert_eq!(rows.len(), 51);
    // Keys (multiples of 8) equal the input in every column.
    for row in rows
        .iter()
        .filter(|row| (row[0] as usize).is_multiple_of(8))
    {
        assert!(
            row[2..].iter().all(|value| (value - row[1]).abs() < 1e-9),
            "{row:?}"
        );
    }
    let stdout = stdout(&output);
    assert!(stdout.contains("run-rfemur.png"), "{stdout}");

    // A spec error exits 1 with the message and writes nothing new.
    let failed = ReportRun::new("[[graph]]\nnme = \"x\"\n");
    let stderr = failed.fails();
    assert!(
        stderr.contains("spec.toml:2:1: unknown field `nme`"),
        "{stderr}"
    );
    assert!(!failed.out().exists());
}

#[test]
fn plot_command_draws_one_graph() {
    let dir = tempfile::tempdir().unwrap();
    let (asf, amc) = cmu_files(0);
    let graph = [
        "--joint", "lfemur", "--axis", "x", "--frames", "600..800", "-n", "20",
    ];
    TestCommand::on_motion("plot", &asf, &amc, &graph)
        .arg("--methods")
        .arg("linear-euler,bezier-euler")
        .arg("--out")
        .arg(dir.path())
        .succeeds();
    let csv = std::fs::read_to_string(dir.path().join("131_04-dance-lfemur-x-N20.csv")).unwrap();
    let shipped = &shipped_graphs().dir;
    assert_eq!(
        csv,
        std::fs::read_to_string(shipped.path().join("graphs/graph1.csv")).unwrap()
    );
}

#[test]
fn video_and_analysis_spec_errors() {
    let video =
        |fields: &str| format!("{DANCE}\n[[video]]\nname = \"v\"\nmotion = \"dance\"\n{fields}\n");
    let analysis = |fields: &str| format!("{DANCE}\n[[analysis]]\nmotion = \"dance\"\n{fields}\n");
    let cases: Vec<(String, &str)> = vec![
        (
            video("scheme = \"slerp\""),
            "spec.toml:9:10: a video with a scheme needs n (frames dropped between keyframes), keys (adaptive keys) or max_error (adaptive keys within that many cm)",
        ),
        (
            video("n = 4"),
            "spec.toml:9:5: n, keys and max_error are only used with a scheme: add scheme = \"...\" or remove them",
        ),
        (
            video("stride = 0"),
            "spec.toml:9:10: stride must be at least 1 (1 renders every frame)",
        ),
        (
            video("scheme = \"spline\"\nn = 4"),
            "spec.toml:9:10: unknown scheme 'spline' (expected linear-euler, bezier-euler, slerp, bezier-slerp or squad)",
        ),
        (
            video("frames = [0, 5000]"),
            "spec.toml:9:10: frame range [0, 5000] is outside motion 'dance' (frames 0 to 1085, 0-based)",
        ),
        (
            video("mp4 = \"yes\""),
            "spec.toml:9:7: invalid type: string \"yes\", expected a boolean",
        ),
        (
            video("fps = 30"),
            "spec.toml:9:1: unknown field `fps`, expected one of `name`, `motion`, `scheme`, `n`, `keys`, `max_error`, `frames`, `stride`, `mp4`, `exports`, `bvh`, `amc`, `dofs`, `camera`",
        ),
        (
            analysis("n = []"),
            "spec.toml:8:5: an analysis lists no schedule: give n = [N, …] (e.g. n = [5, 10, 20, 40]), keys = [K, …] or max_error = [CM, …]",
        ),
        (
            analysis("n = [5, 2000]"),
            "spec.toml:8:9: n = 2000 leaves only keyframe 0 in 1086 frames, so nothing is interpolated (n must be below 1085)",
        ),
        (
            analysis("n = [5]\nschemes = []"),
            "spec.toml:9:11: schemes lists no scheme (leave it out for every scheme)",
        ),
        (
            video("scheme = \"slerp\"\nn = 4\nkeys = 40"),
            "spec.toml:11:8: give one of n, keys and max_error, not several",
        ),
        (
            video("scheme = \"slerp\"\nkeys = 1"),
            "spec.toml:10:8: keys = 1: adaptive keys need at least 2 (the first and the last frame) and fewer than the motion's 1086 frames, so that something is interpolated",
        ),
        (
            video("scheme = \"slerp\"\nmax_error = 0"),
            "spec.toml:10:13: max_error must be a positive number of centimetres, found 0",
        ),
        (
            video("keys = 40"),
            "spec.toml:9:8: n, keys and max_error are only used with a scheme: add scheme = \"...\" or remove them",
        ),
        (
            analysis("keys = [52, 1086]"),
            "spec.toml:8:13: keys = 1086: adaptive keys need at least 2 (the first and the last frame) and fewer than the motion's 1086 frames, so that something is interpolated",
        ),
        (
            analysis("max_error = [2, -1]"),
            "spec.toml:8:17: max_error must be a positive number of centimetres, found -1",
        ),
    ];
    assert_spec_errors(&cases);

    // A valid analysis expands to every scheme at every N, without repeats.
    let spec = Spec::parse(
        Path::new("spec.toml"),
        &analysis("n = [5, 10, 5]"),
        Some(&data_dir()),
    )
    .unwrap();
    assert_eq!(spec.analysis_cases().len(), 2 * Scheme::ALL.len());

    // Adaptive schedules go wherever N goes: a key count and an error bound.
    let spec = Spec::parse(
        Path::new("spec.toml"),
        &format!(
            "{}\n[[video]]\nname = \"v\"\nmotion = \"dance\"\nscheme = \"slerp\"\nmax_error = 2.5\n",
            analysis("n = [5]\nkeys = [52, 52]\nschemes = [\"squad\"]")
        ),
        Some(&data_dir()),
    )
    .unwrap();
    let schedules: Vec<Schedule> = spec.analyses.iter().map(|case| case.schedule).collect();
    assert_eq!(
        schedules,
        [Schedule::Uniform(5), Schedule::Adaptive(Budget::Keys(52))]
    );
    let overlay = spec.videos[0].scheme.as_ref().unwrap();
    assert_eq!(
        overlay.schedule,
        Schedule::Adaptive(Budget::MaxErrorCm(2.5))
    );
}

#[test]
fn keyframes_are_marked_once_when_shared_and_per_scheme_when_adaptive() {
    use mocap_interp::plot::series::{GraphSeries, SchemeSeries};
    use mocap_interp::plot::{GraphLabels, joint_angle_figure};
    let series = |keys: [Vec<usize>; 2]| GraphSeries {
        frames: (0..=10).collect(),
        input: (0..=10).map(f64::from).collect(),
        schemes: [Scheme::LinearEuler, Scheme::BezierSlerp]
            .into_iter()
            .zip(keys)
            .map(|(scheme, keyframes)| SchemeSeries {
                scheme: scheme.into(),
                values: (0..=10).map(f64::from).collect(),
                keyframes,
            })
            .collect(),
    };
    let labels = |schedule: &Schedule| {
        let (_, chart) = joint_angle_figure(
            &series(match schedule {
                Schedule::Uniform(_) => [vec![0, 5, 10], vec![0, 5, 10]],
                Schedule::Adaptive(_) => [vec![0, 3, 10], vec![0, 7, 10]],
            }),
            &GraphLabels {
                motion: "m",
                joint: "lfemur",
                axis: "x",
                schedule,
                title: None,
            },
        );
        chart
            .marks
            .iter()
            .map(|marks| (marks.label.clone(), marks.points.len()))
            .collect::<Vec<_>>()
    };
    assert_eq!(labels(&Schedule::Uniform(4)), [("keyframe".to_string(), 3)]);
    assert_eq!(
        labels(&Schedule::Adaptive(Budget::Keys(3))),
        [
            ("linear Euler keys".to_string(), 3),
            ("Bezier SLERP keys".to_string(), 3)
        ]
    );
}
