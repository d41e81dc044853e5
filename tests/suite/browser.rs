//! The report in a real browser: renders a small report (short preview
//! stride) into a temporary folder, opens it in headless Chromium at 800 and
//! 1200 px wide inside a harness page of the test's own, and fails on any
//! console message, a broken image, anything wider than the page, a video
//! that does not load (no duration) or seek, or an error curve whose click
//! does not seek its video. The harness writes its findings into its own DOM,
//! which Chromium prints (`--dump-dom`) once the page's virtual time is spent.
//!
//! Chromium comes from `scripts/install-deps` (Debian's `chromium`). Without
//! it the test is skipped with a message, except under `CI=true`, where it
//! fails.

use std::path::Path;
use std::process::Command;

use crate::util::{RUN_MOTION, ReportRun, ci_requires, stderr};

const WIDTHS: [u32; 2] = [800, 1200];

/// The harness page: one iframe per width, each checked in turn; the result
/// (JSON) goes into `#result` with `data-done` set.
const HARNESS: &str = r#"<!doctype html>
<html><head><meta charset="utf-8"><title>report check</title></head><body>
<pre id="result">running</pre>
<div id="frames"></div>
<iframe id="gate" src="about:blank" style="display:none"></iframe>
<script>
"use strict";
const WIDTHS = __WIDTHS__;
// The page's load event (which --dump-dom waits for) waits for this frame,
// whose document stays open until the checks are done: real time, not virtual.
const gate = document.getElementById('gate');
gate.contentDocument.open();
function within(ms, promise, what) {
  return Promise.race([promise, new Promise((_, fail) => setTimeout(() => fail(new Error(what + ": timed out")), ms))]);
}
function once(target, name) { return new Promise(done => target.addEventListener(name, done, { once: true })); }
function load(width) {
  const frame = document.createElement('iframe');
  frame.style.cssText = 'border:0;height:900px;width:' + width + 'px';
  frame.src = 'report.html';
  document.getElementById('frames').appendChild(frame);
  return within(20000, once(frame, 'load'), 'loading the report at ' + width + ' px').then(() => frame);
}
function overflow(doc, problems) {
  const page = doc.documentElement.clientWidth;
  if (doc.documentElement.scrollWidth > page) {
    problems.push('the page scrolls sideways: ' + doc.documentElement.scrollWidth + ' px wide in ' + page + ' px');
  }
  for (const element of doc.body.querySelectorAll('*')) {
    const box = element.getBoundingClientRect();
    if (box.width > 0 && box.right > page + 1) {
      problems.push('<' + element.tagName.toLowerCase() + (element.id ? ' id=' + element.id : '') +
        (element.className && typeof element.className === 'string' ? ' class=' + element.className : '') +
        '> reaches ' + Math.round(box.right) + ' px of ' + page);
      if (problems.length > 8) { break; }
    }
  }
}
async function images(doc, problems) {
  for (const image of doc.images) {
    image.loading = 'eager';
    if (!image.complete) {
      await within(10000, Promise.race([once(image, 'load'), once(image, 'error')]), 'image ' + image.getAttribute('src')).catch(e => problems.push(e.message));
    }
    if (!(image.naturalWidth > 0)) { problems.push('broken image: ' + image.getAttribute('src')); }
    else if (image.getBoundingClientRect().width > 0) {
      const box = image.getBoundingClientRect();
      const drawn = box.width / box.height, natural = image.naturalWidth / image.naturalHeight;
      if (Math.abs(drawn / natural - 1) > 0.02) { problems.push('image drawn out of proportion: ' + image.getAttribute('src')); }
    }
  }
}
async function seekTo(video, time, what) {
  const seeked = once(video, 'seeked');
  video.currentTime = time;
  await within(10000, seeked, what);
}
async function videos(doc, problems, facts) {
  for (const video of doc.querySelectorAll('video')) {
    const name = video.querySelector('source').getAttribute('src');
    try {
      if (!(video.readyState >= 1)) {
        video.preload = 'auto';
        video.load();
        await within(10000, Promise.race([once(video, 'loadedmetadata'), once(video, 'error').then(() => { throw new Error('error ' + (video.error && video.error.code)); })]), 'metadata');
      }
      if (!(isFinite(video.duration) && video.duration > 0)) { throw new Error('no duration'); }
      const target = video.duration / 2;
      await seekTo(video, target, 'seeking');
      if (Math.abs(video.currentTime - target) > 0.1) { throw new Error('seeking to ' + target + ' s went to ' + video.currentTime); }
      facts.videos += 1;
    } catch (error) { problems.push('video ' + name + ': ' + error.message); }
  }
}
async function curves(win, doc, problems, facts) {
  for (const player of doc.querySelectorAll('.player')) {
    const video = player.querySelector('video'), svg = player.querySelector('svg'), cursor = svg.querySelector('.cursor');
    const name = video.querySelector('source').getAttribute('src');
    try {
      await seekTo(video, 0, 'rewinding');
      const box = svg.getBoundingClientRect(), d = svg.dataset;
      const fraction = 0.75;
      const frame = +d.from + fraction * (+d.to - +d.from);
      const expected = Math.min(video.duration, ((frame - +d.first) / +d.step + 0.5) / +d.fps);
      const seeked = once(video, 'seeked');
      svg.dispatchEvent(new win.MouseEvent('click', { bubbles: true, clientX: box.left + fraction * box.width, clientY: box.top + box.height / 2 }));
      await within(10000, seeked, 'a click on the error curve did not seek');
      if (Math.abs(video.currentTime - expected) > 0.1) { throw new Error('the click sought ' + video.currentTime + ' s, not ' + expected + ' s'); }
      const x = +cursor.getAttribute('x1');
      if (Math.abs(x - fraction * 1000) > 1000 / (+d.to - +d.from) * +d.step + 1) { throw new Error('the cursor is at ' + x + ' after the click'); }
      facts.curves += 1;
    } catch (error) { problems.push('error curve of ' + name + ': ' + error.message); }
  }
}
async function check(width) {
  const problems = [], facts = { videos: 0, curves: 0, images: 0 };
  try {
    const frame = await load(width);
    const doc = frame.contentDocument;
    facts.images = doc.images.length;
    await images(doc, problems);
    overflow(doc, problems);
    await videos(doc, problems, facts);
    await curves(frame.contentWindow, doc, problems, facts);
  } catch (error) { problems.push(String(error && error.message || error)); }
  return { width, problems, facts };
}
(async () => {
  const results = [];
  for (const width of WIDTHS) { results.push(await check(width)); }
  const out = document.getElementById('result');
  out.textContent = JSON.stringify(results);
  out.dataset.done = 'yes';
  gate.contentDocument.close();
})();
</script></body></html>
"#;

/// The browser, if there is one.
fn chromium() -> Option<&'static str> {
    ["chromium", "chromium-browser"].into_iter().find(|name| {
        Command::new(name)
            .arg("--version")
            .output()
            .is_ok_and(|output| output.status.success())
    })
}

/// A small spec (the run clip: a graph, a video, an analysis, a tiny
/// keyframe study) and its report; `None` if the report cannot render here
/// (no renderer) and the test may skip.
fn render_report() -> Option<ReportRun> {
    let run = ReportRun::new(&format!(
        "{RUN_MOTION}\n\
         [[graph]]\nname = \"run-lfemur\"\nmotion = \"run\"\njoint = \"lfemur\"\naxis = \"x\"\nframes = [0, 140]\nn = 10\n\
         schemes = [\"linear-euler\", \"slerp\"]\n\n\
         [[video]]\nname = \"run-bezier-euler\"\nmotion = \"run\"\nscheme = \"bezier-euler\"\nn = 10\n\n\
         [[analysis]]\nmotion = \"run\"\nn = [4, 10, 20]\n\n\
         [[keyframe_study]]\nname = \"run-keys\"\nmotion = \"run\"\nkeys = [8, 15]\nschemes = [\"slerp\"]\nbounds = [5]\n"
    ))
    .preview_stride(2);
    run.run_rendered()?;
    Some(run)
}

/// Opens the harness in headless Chromium: the DOM it printed, and every
/// console line it logged.
fn run_harness(browser: &str, harness: &Path, profile: &Path) -> (String, Vec<String>) {
    let output = Command::new("timeout")
        .arg("170")
        .arg(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--mute-audio",
            "--allow-file-access-from-files",
            "--autoplay-policy=no-user-gesture-required",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1300,1000",
            "--dump-dom",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("file://{}", harness.display()))
        .output()
        .expect("chromium runs");
    let console = stderr(&output)
        .lines()
        .filter(|line| line.contains("CONSOLE"))
        .map(str::to_string)
        .collect();
    (
        String::from_utf8_lossy(&output.stdout).into_owned(),
        console,
    )
}

/// The JSON the harness wrote into `<pre id="result" data-done="yes">`.
fn harness_result(dom: &str) -> serde_json::Value {
    let start = dom
        .find("data-done=\"yes\">")
        .unwrap_or_else(|| panic!("the harness did not finish; the page was:\n{dom}"));
    let rest = &dom[start + "data-done=\"yes\">".len()..];
    let text = &rest[..rest.find("</pre>").expect("the result ends")];
    let text = text
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    serde_json::from_str(&text).unwrap_or_else(|error| panic!("{error}: {text}"))
}

#[test]
fn the_report_works_in_headless_chromium_at_800_and_1200_px() {
    let Some(browser) = chromium() else {
        ci_requires("chromium", "not installed");
        return;
    };
    let Some(report) = render_report() else {
        return;
    };
    let (dir, out) = (report.dir(), report.out());
    let harness = out.join("harness.html");
    let widths = format!("{WIDTHS:?}");
    std::fs::write(&harness, HARNESS.replace("__WIDTHS__", &widths)).unwrap();
    let (dom, console) = run_harness(browser, &harness, &dir.path().join("profile"));
    assert!(
        console.is_empty(),
        "the report logged console messages:\n{}",
        console.join("\n")
    );
    let results = harness_result(&dom);
    let results = results.as_array().expect("one result per width");
    let mut problems = Vec::new();
    for result in results {
        for problem in result["problems"].as_array().unwrap() {
            problems.push(format!(
                "at {} px: {}",
                result["width"],
                problem.as_str().unwrap()
            ));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    for result in results {
        let (width, facts) = (&result["width"], &result["facts"]);
        assert!(
            facts["images"].as_u64().unwrap() > 5,
            "images shown: {facts}"
        );
        assert_eq!(
            facts["videos"], 1,
            "the video loaded and sought at {width} px"
        );
        assert_eq!(facts["curves"], 1, "the error curve sought at {width} px");
    }
}
