//! The `[[motion]]` tables: their files read (ASF + AMC, or one BVH file
//! with its unit), with errors that point at the spec and at the file.

#[allow(unused_imports)]
use super::*;

/// The `[[motion]]` tables, their files read.
pub(super) fn read_motions(
    locator: &Locator<'_>,
    entries: &[Spanned<MotionEntry>],
    data_dir: &Path,
) -> Result<Vec<SpecMotion>, SpecError> {
    let mut motions: Vec<SpecMotion> = Vec::new();
    for entry in entries {
        let entry = entry.get_ref();
        check_new_name(
            locator,
            &entry.name,
            "motion",
            "",
            motions.iter().map(|motion| motion.name.as_str()),
        )?;
        motions.push(read_motion(locator, entry, data_dir)?);
    }
    Ok(motions)
}

/// One `[[motion]]` table's files: `file` (BVH, in `unit`), or `skeleton`
/// (ASF) and `motion` (AMC).
pub(super) fn read_motion(
    locator: &Locator<'_>,
    entry: &MotionEntry,
    data_dir: &Path,
) -> Result<SpecMotion, SpecError> {
    let data_error = |spanned: &Spanned<String>, source: FormatError| {
        data_file_error(locator, spanned, source, data_dir)
    };
    let name = entry.name.get_ref().clone();
    let unit = match &entry.unit {
        None => LengthUnit::Cm,
        Some(unit) => LengthUnit::ALL
            .into_iter()
            .find(|known| known.name() == unit.get_ref())
            .ok_or_else(|| {
                locator.at(
                    unit,
                    format_args!(
                        "unit = \"{}\": expected \"m\", \"cm\", \"mm\" or \"in\" (the BVH file's length unit)",
                        unit.get_ref()
                    ),
                )
            })?,
    };
    match (&entry.file, &entry.skeleton, &entry.motion) {
        (Some(file), None, None) => {
            let path = data_dir.join(file.get_ref());
            match read_skeleton_file(&path, unit).map_err(|error| data_error(file, error))? {
                SkeletonFile::Bvh(skeleton, motion) => Ok(SpecMotion {
                    name,
                    skeleton_path: path.clone(),
                    motion_path: path,
                    skeleton,
                    motion,
                    unit,
                }),
                SkeletonFile::Asf(_) => Err(locator.at(
                    file,
                    format_args!(
                        "{} is an ASF skeleton, not a BVH file: give it as skeleton = \"…\" with its motion = \"….amc\"",
                        path.display()
                    ),
                )),
            }
        }
        (Some(file), _, _) => Err(locator.at(
            file,
            "give either file (a BVH file, skeleton and motion in one) or skeleton and motion (ASF and AMC), not both",
        )),
        (None, Some(skeleton), Some(motion)) => {
            if let Some(unit) = &entry.unit {
                return Err(locator.at(
                    unit,
                    "unit is for a BVH file (file = \"….bvh\"); an ASF skeleton's lengths come from its :units",
                ));
            }
            let skeleton_path = data_dir.join(skeleton.get_ref());
            let motion_path = data_dir.join(motion.get_ref());
            let asf = read_asf(&skeleton_path).map_err(|error| data_error(skeleton, error))?;
            let amc = read_amc(&motion_path, &asf).map_err(|error| data_error(motion, error))?;
            Ok(SpecMotion {
                name,
                skeleton_path,
                motion_path,
                skeleton: asf,
                motion: amc,
                unit,
            })
        }
        (None, _, _) => Err(locator.at(
            &entry.name,
            format_args!(
                "motion '{name}' needs file = \"….bvh\", or skeleton = \"….asf\" and motion = \"….amc\""
            ),
        )),
    }
}

/// A data file named at `spanned` could not be read.
pub(super) fn data_file_error<T>(
    locator: &Locator<'_>,
    spanned: &Spanned<T>,
    source: FormatError,
    data_dir: &Path,
) -> SpecError {
    let (line, column) = line_and_column(locator.text, spanned.span().start);
    match source {
        FormatError::Io { source, path } if source.kind() == std::io::ErrorKind::NotFound => {
            locator.at(
                spanned,
                format_args!(
                    "no such file: {} (data folder {})",
                    path.display(),
                    data_dir.display()
                ),
            )
        }
        source => SpecError::Data {
            path: locator.path.to_path_buf(),
            line,
            column,
            source,
        },
    }
}
