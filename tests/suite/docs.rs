//! The documentation: README.md is the front door (at most 10 KB), every
//! relative link in README.md, ARCHITECTURE.md and docs/*.md reaches a file
//! (and its `#anchor` a heading there), and every page in docs/ can be
//! reached from the README by following links. The scheme count and names
//! they state are the registry's.

use std::collections::{BTreeSet, VecDeque};
use std::path::{Component, Path, PathBuf};

/// The README's budget: a front door, not the manual.
const README_MAX_BYTES: u64 = 10 * 1024;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// README.md, ARCHITECTURE.md and every Markdown page in docs/, relative to
/// the repository root.
fn pages() -> Vec<PathBuf> {
    let mut pages = vec![PathBuf::from("README.md"), PathBuf::from("ARCHITECTURE.md")];
    let mut guide: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .expect("a docs/ folder")
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|extension| extension == "md"))
        .map(|path| path.strip_prefix(root()).unwrap().to_path_buf())
        .collect();
    guide.sort();
    pages.extend(guide);
    pages
}

/// The prose of a Markdown text: fenced code blocks and inline code spans
/// removed (links there are examples, not links).
fn prose(text: &str) -> String {
    let mut in_fence = false;
    let mut kept = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_fence = !in_fence;
            continue;
        }
        if !in_fence {
            let mut spans = line.split('`');
            // Even pieces are outside code spans.
            let mut outside = true;
            for piece in spans.by_ref() {
                if outside {
                    kept.push_str(piece);
                }
                outside = !outside;
            }
            kept.push('\n');
        }
    }
    kept
}

/// Every `[text](target)` and `![alt](target)` target in the prose.
fn link_targets(text: &str) -> Vec<String> {
    let prose = prose(text);
    let mut targets = Vec::new();
    let mut rest = prose.as_str();
    while let Some(start) = rest.find("](") {
        rest = &rest[start + 2..];
        let Some(end) = rest.find(')') else { break };
        let target = rest[..end].trim();
        if !target.is_empty() && !target.contains(char::is_whitespace) {
            targets.push(target.to_string());
        }
        rest = &rest[end..];
    }
    targets
}

/// GitHub's anchor for a heading: lower case, punctuation dropped, spaces
/// as hyphens.
fn anchor_of(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a Markdown text's headings.
fn anchors(text: &str) -> BTreeSet<String> {
    let mut in_fence = false;
    let mut anchors = BTreeSet::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_fence = !in_fence;
        } else if !in_fence && line.starts_with('#') {
            anchors.insert(anchor_of(line.trim_start_matches('#')));
        }
    }
    anchors
}

/// `path` with `.` and `..` folded away (without touching the disk).
fn normalise(path: &Path) -> PathBuf {
    let mut folded = PathBuf::new();
    for component in path.components() {
        match component {
            Component::CurDir => {}
            Component::ParentDir => {
                folded.pop();
            }
            other => folded.push(other),
        }
    }
    folded
}

/// A page's relative links, resolved: (target file relative to the root,
/// anchor or "").
fn relative_links(page: &Path) -> Vec<(PathBuf, String)> {
    let text = std::fs::read_to_string(root().join(page)).unwrap();
    let folder = page.parent().unwrap_or(Path::new(""));
    link_targets(&text)
        .into_iter()
        .filter(|target| !target.contains("://") && !target.starts_with("mailto:"))
        .map(|target| {
            let (file, anchor) = target.split_once('#').unwrap_or((&target, ""));
            let file = if file.is_empty() {
                page.to_path_buf()
            } else {
                normalise(&folder.join(file))
            };
            (file, anchor.to_string())
        })
        .collect()
}

#[test]
fn every_relative_link_reaches_a_file_and_every_anchor_a_heading() {
    let mut broken = Vec::new();
    for page in pages() {
        for (file, anchor) in relative_links(&page) {
            let path = root().join(&file);
            if !path.exists() {
                broken.push(format!(
                    "{}: {} does not exist",
                    page.display(),
                    file.display()
                ));
            } else if !anchor.is_empty() {
                let text = std::fs::read_to_string(&path).unwrap();
                if !anchors(&text).contains(&anchor) {
                    broken.push(format!(
                        "{}: {} has no heading #{anchor}",
                        page.display(),
                        file.display()
                    ));
                }
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn every_docs_page_is_reachable_from_the_readme() {
    let mut reached = BTreeSet::from([PathBuf::from("README.md")]);
    let mut queue = VecDeque::from([PathBuf::from("README.md")]);
    while let Some(page) = queue.pop_front() {
        for (file, _) in relative_links(&page) {
            let is_page = file.extension().is_some_and(|extension| extension == "md");
            if is_page && root().join(&file).is_file() && reached.insert(file.clone()) {
                queue.push_back(file);
            }
        }
    }
    let unreached: Vec<String> = pages()
        .into_iter()
        .filter(|page| !reached.contains(page))
        .map(|page| page.display().to_string())
        .collect();
    assert!(
        unreached.is_empty(),
        "not reachable from README.md: {unreached:?}"
    );
}

#[test]
fn the_readme_is_a_front_door() {
    let size = std::fs::metadata(root().join("README.md")).unwrap().len();
    assert!(
        size <= README_MAX_BYTES,
        "README.md is {size} bytes, over {README_MAX_BYTES}"
    );
}

#[test]
fn the_link_check_sees_links_and_anchors_as_github_does() {
    // A check that could not fail would prove nothing: these must be found.
    let text = "See [a](a.md#b-c), ![p](img/p.png) and `[not](code.md)`.\n\
                ```\n[nor](fenced.md)\n```\n";
    assert_eq!(link_targets(text), ["a.md#b-c", "img/p.png"]);
    assert_eq!(
        anchor_of(" What it writes: `summary.json`"),
        "what-it-writes-summaryjson"
    );
    assert_eq!(
        anchor_of("BVH export (for Blender, MotionBuilder and other tools)"),
        "bvh-export-for-blender-motionbuilder-and-other-tools"
    );
    assert_eq!(
        normalise(Path::new("docs/../ARCHITECTURE.md")),
        Path::new("ARCHITECTURE.md")
    );
}

#[test]
fn the_scheme_count_and_names_said_in_the_docs_are_the_registrys() {
    use mocap_interp::Scheme;
    const NUMBERS: [&str; 10] = [
        "no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine",
    ];
    let count = NUMBERS[Scheme::COUNT];
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let schemes = std::fs::read_to_string(root().join("docs/schemes.md"))
        .unwrap()
        .to_lowercase();
    assert!(
        readme.contains(&format!("one of {count} schemes")),
        "README.md: the scheme count"
    );
    assert!(
        env!("CARGO_PKG_DESCRIPTION").contains(&format!("{count} schemes")),
        "Cargo.toml's description: the scheme count"
    );
    for scheme in Scheme::ALL {
        let name = format!("`{}`", scheme.name());
        assert!(readme.contains(&name), "README.md names {name}");
        let title = scheme.title().to_lowercase();
        assert!(
            schemes.contains(&title),
            "docs/schemes.md describes {title}"
        );
    }
}
