//! Qualisys Track Manager real-time protocol: packets, the client session, and the 6D
//! parameters' body names.

pub mod client;
pub mod packet;

/// Body names of a `GetParameters 6D` answer, in index order (`The_6D/Body/Name`).
pub fn six_d_body_names(xml: &str) -> Vec<String> {
    let Some(start) = xml.find("<The_6D>") else {
        return Vec::new();
    };
    let end = xml[start..]
        .find("</The_6D>")
        .map(|e| start + e)
        .unwrap_or(xml.len());
    let section = &xml[start..end];
    let mut names = Vec::new();
    let mut rest = section;
    while let Some(b) = rest.find("<Body>") {
        let after = &rest[b + 6..];
        let body_end = after.find("</Body>").unwrap_or(after.len());
        let body = &after[..body_end];
        if let (Some(n0), Some(n1)) = (body.find("<Name>"), body.find("</Name>")) {
            if n1 > n0 {
                names.push(body[n0 + 6..n1].trim().to_string());
            }
        }
        rest = &after[body_end..];
    }
    names
}

/// The index of `name` among the 6D bodies: absent or ambiguous is an error naming the bodies.
/// A rigid body that QTM does not name exactly once.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BodyError {
    #[error("rigid body `{name}` is not among QTM's 6D bodies {names:?}")]
    Missing { name: String, names: Vec<String> },
    #[error("rigid body `{name}` is ambiguous: {} bodies share the name (indices {indices:?})", indices.len())]
    Ambiguous { name: String, indices: Vec<usize> },
}

pub fn resolve_body(names: &[String], name: &str) -> Result<usize, BodyError> {
    let hits: Vec<usize> = names
        .iter()
        .enumerate()
        .filter(|(_, n)| *n == name)
        .map(|(i, _)| i)
        .collect();
    match hits.as_slice() {
        [i] => Ok(*i),
        [] => Err(BodyError::Missing {
            name: name.to_string(),
            names: names.to_vec(),
        }),
        many => Err(BodyError::Ambiguous {
            name: name.to_string(),
            indices: many.to_vec(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn body_names_and_resolution() {
        let xml = "<QTM_Parameters_Ver_1.25><The_6D><Bodies>3</Bodies><Body><Name>wand</Name><Points/></Body>\
                   <Body><Name>tanker</Name></Body><Body><Name>wand</Name></Body></The_6D></QTM_Parameters_Ver_1.25>";
        let names = six_d_body_names(xml);
        assert_eq!(names, ["wand", "tanker", "wand"]);
        assert_eq!(resolve_body(&names, "tanker"), Ok(1));
        assert!(resolve_body(&names, "wand")
            .unwrap_err()
            .to_string()
            .contains("ambiguous"));
        assert!(resolve_body(&names, "barge")
            .unwrap_err()
            .to_string()
            .contains("not among"));
        assert!(six_d_body_names("<nothing/>").is_empty());
    }
}
