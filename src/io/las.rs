//! ASPRS LAS and LAZ (compressed LAS) point clouds, read with the `las` crate (its `laz`
//! feature decompresses LAZ): LiDAR files are a family of formats (versions 1.0–1.4, eleven
//! point record formats, compression, extended records) that a hand-written reader would
//! cover far less well.
//!
//! Only x, y, z are kept, with the header's scale and offset applied. The points are read in
//! blocks of [`BLOCK`], so memory grows with the points the file really holds, never with
//! the count its header claims. The crate reads from an owned stream: a file's bytes are
//! handed to it (bytes only borrowed, as by [`super::parse_cloud`], are copied once).

use std::io::Cursor;

use nalgebra::Vector3;

use super::error::{IoError, Location};

/// Points decoded per call to the `las` reader.
const BLOCK: u64 = 1 << 16;

/// Whether `bytes` open like a LAS or LAZ file (the file signature `LASF`).
pub(crate) fn is_las(bytes: &[u8]) -> bool {
    bytes.starts_with(b"LASF")
}

/// The points of a LAS/LAZ file held in memory (finite or not) and the unit its coordinate
/// reference system states ([`las_units`]).
pub(crate) fn parse(
    bytes: Vec<u8>,
    name: &str,
) -> Result<(Vec<Vector3<f64>>, Option<String>), IoError> {
    if !is_las(&bytes) {
        return Err(IoError::BadHeader {
            name: name.to_string(),
            at: Location::Byte(0),
            why: "not a LAS/LAZ file (it must start with 'LASF')".to_string(),
        });
    }
    let mut reader = las::Reader::new(Cursor::new(bytes)).map_err(|e| IoError::BadHeader {
        name: name.to_string(),
        at: Location::Byte(0),
        why: format!("not a readable LAS/LAZ header: {e}"),
    })?;
    let header = reader.header();
    let claimed = header.number_of_points();
    let units = las_units(header);
    let mut points = Vec::new();
    let mut block = las::PointDataBuilder::new().for_header(header).build();
    while (points.len() as u64) < claimed {
        let want = BLOCK.min(claimed - points.len() as u64);
        let got = reader
            .fill_points(want, &mut block)
            .map_err(|e| truncated(name, claimed, points.len(), &e.to_string()))?;
        if got == 0 {
            return Err(truncated(name, claimed, points.len(), "end of file"));
        }
        points.extend(
            block
                .x()
                .zip(block.y())
                .zip(block.z())
                .map(|((x, y), z)| Vector3::new(x, y, z)),
        );
    }
    Ok((points, units))
}

fn truncated(name: &str, claimed: u64, read: usize, why: &str) -> IoError {
    IoError::Truncated {
        name: name.to_string(),
        at: Location::Byte(0),
        expected: format!("{claimed} points (the header's count)"),
        found: format!("{read} points, then {why}"),
    }
}

/// The length unit of a LAS file's coordinates: `m` when its coordinate reference system is
/// projected in metres, else `None` (unknown). The rule, kept simple:
/// - a WKT CRS whose text starts `PROJCS` or `PROJCRS` and whose last `UNIT[`/`LENGTHUNIT[`
///   (the projection's linear unit) names metre or meter;
/// - a GeoTIFF CRS whose `ProjLinearUnitsGeoKey` (3076) is EPSG 9001 (metre).
///
/// Geographic CRSs (degrees) and files without a CRS state no length unit.
pub(crate) fn las_units(header: &las::Header) -> Option<String> {
    if let Some(wkt) = header.get_wkt_crs_bytes() {
        return wkt_units(&String::from_utf8_lossy(wkt));
    }
    let geotiff = header.get_geotiff_crs().ok()??;
    let metres = geotiff
        .entries
        .iter()
        .any(|k| k.id == 3076 && matches!(k.data, las::crs::GeoTiffData::U16(9001)));
    metres.then(|| "m".to_string())
}

/// The unit of a projected WKT CRS (see [`las_units`]).
fn wkt_units(wkt: &str) -> Option<String> {
    let t = wkt.trim_start().to_ascii_uppercase();
    if !(t.starts_with("PROJCS") || t.starts_with("PROJCRS")) {
        return None;
    }
    let at = t.rfind("UNIT[")?;
    let name = t[at + 5..].trim_start().strip_prefix('"')?;
    let name = &name[..name.find('"')?];
    matches!(name, "METRE" | "METER" | "METRES" | "METERS").then(|| "m".to_string())
}

#[cfg(test)]
mod tests {
    use super::wkt_units;

    #[test]
    fn projected_wkt_in_metres() {
        let utm = r#"PROJCS["WGS 84 / UTM zone 10N",GEOGCS["WGS 84",UNIT["degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],UNIT["metre",1]]"#;
        assert_eq!(wkt_units(utm).as_deref(), Some("m"));
        let wkt2 = r#"PROJCRS["x",BASEGEOGCRS["y",ANGLEUNIT["degree",0.01]],CS[Cartesian,2],LENGTHUNIT["meter",1]]"#;
        assert_eq!(wkt_units(wkt2).as_deref(), Some("m"));
        let feet =
            r#"PROJCS["NAD83 / Oregon",GEOGCS["NAD83",UNIT["degree",0.01]],UNIT["foot",0.3048]]"#;
        assert_eq!(wkt_units(feet), None);
        let geographic = r#"GEOGCS["WGS 84",UNIT["degree",0.0174532925199433]]"#;
        assert_eq!(wkt_units(geographic), None);
        assert_eq!(wkt_units("PROJCS[\"broken"), None);
    }
}
