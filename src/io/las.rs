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

/// Points decoded per call to the `las` reader, at most.
const BLOCK: u64 = 1 << 16;

/// Bytes of point records decoded per call, at most: a record may be up to 64 KiB long (extra
/// bytes), and a block of [`BLOCK`] such records would be 4 GiB.
const BLOCK_BYTES: u64 = 16 << 20;

/// The fewest bytes a LAZ chunk takes in the file: its first point is stored whole, and the
/// smallest point record (format 0) is 20 bytes.
const MIN_CHUNK_BYTES: u64 = 20;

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
    check_chunk_table(&bytes, name)?;
    let len = bytes.len() as u64;
    // Offset to point data (bytes 96..100), as the file states it.
    let data_start = bytes.get(96..100).map_or(0, |b| {
        u64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    });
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
    let record = (block.record_len() as u64).max(1);
    let compressed = header.point_format().is_compressed;
    // Uncompressed records are fixed-size: a count the file cannot hold is refused at once.
    if !compressed && claimed.saturating_mul(record) > len.saturating_sub(data_start) {
        let holds = len.saturating_sub(data_start) / record;
        return Err(truncated(name, claimed, holds as usize, "end of file"));
    }
    let per_call = (BLOCK_BYTES / record).clamp(1, BLOCK);
    while (points.len() as u64) < claimed {
        let want = per_call.min(claimed - points.len() as u64);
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

/// Refuses a LAZ chunk table that claims more chunks than the point data could hold
/// ([`MIN_CHUNK_BYTES`] each), before the `laz` crate allocates a table entry for each. The
/// table is found as `laz` finds it: its offset is the first 8 bytes of the point data, or, when
/// that offset is not past the data's start, the file's last 8 bytes. Anything else that is
/// wrong is left to the `las` and `laz` readers, which report it.
fn check_chunk_table(bytes: &[u8], name: &str) -> Result<(), IoError> {
    let at = |o: u64, n: usize| {
        let o = usize::try_from(o).ok()?;
        bytes.get(o..o.checked_add(n)?)
    };
    let u32_at = |o: u64| at(o, 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    let i64_at = |o: u64| at(o, 8).map(|b| i64::from_le_bytes(b.try_into().unwrap_or([0; 8])));
    // Point data format (byte 104): bit 7 or 6 marks LAZ.
    if bytes.get(104).is_none_or(|f| f & 0xC0 == 0) {
        return Ok(());
    }
    let Some(start) = u32_at(96).map(u64::from) else {
        return Ok(());
    };
    let Some(mut table) = i64_at(start) else {
        return Ok(());
    };
    if table <= start as i64 {
        match i64_at((bytes.len() as u64).saturating_sub(8)) {
            Some(t) if t > start as i64 => table = t,
            _ => return Ok(()),
        }
    }
    let table = table as u64;
    let Some(chunks) = u32_at(table.saturating_add(4)) else {
        return Err(IoError::Truncated {
            name: name.to_string(),
            at: Location::Byte(table),
            expected: "the LAZ chunk table".to_string(),
            found: format!("the end of the file at byte {}", bytes.len()),
        });
    };
    let data = table.saturating_sub(start + 8);
    if u64::from(chunks) > data / MIN_CHUNK_BYTES {
        return Err(IoError::BadHeader {
            name: name.to_string(),
            at: Location::Byte(table + 4),
            why: format!(
                "the LAZ chunk table claims {chunks} chunks, more than the {data} bytes of \
                 compressed points could hold"
            ),
        });
    }
    Ok(())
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
