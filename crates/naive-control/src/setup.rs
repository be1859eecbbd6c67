//! Turning user input (controller lists, `--set ID.PARAM=VALUE` overrides) into validated,
//! built controllers — before anything runs.

use crate::control::ControllerId;
use crate::engine::{AnyController, LawId};
use crate::error::{ConfigError, Field, Setting};
use crate::params::parse_number;

/// One `ID.PARAM=VALUE` override: of a law by its name (`C` = [`LawId`]: a built-in id or an
/// installed law of one's own), or of a study file's controller by its name (`C` = `String`,
/// see [`crate::study_file`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Override<C = LawId> {
    /// the controller
    pub controller: C,
    /// the parameter name
    pub param: String,
    /// the value
    pub value: f64,
}

impl<C> std::str::FromStr for Override<C>
where
    C: std::str::FromStr,
    ConfigError: From<C::Err>,
{
    type Err = ConfigError;

    /// Parse `ID.PARAM=VALUE` (e.g. `pd.k1=1.2`). The id and the number are checked here; the
    /// parameter name and range when the controller is built.
    fn from_str(text: &str) -> Result<Self, ConfigError> {
        let malformed = |reason: &str| ConfigError::Malformed {
            what: Setting::Override.into(),
            text: text.to_string(),
            reason: reason.to_string(),
        };
        let (key, value) = text
            .split_once('=')
            .ok_or_else(|| malformed("expected ID.PARAM=VALUE, e.g. pd.k1=1.2"))?;
        let (id, param) = key
            .trim()
            .split_once('.')
            .ok_or_else(|| malformed("expected ID.PARAM before '=', e.g. pd.k1"))?;
        if id.is_empty() {
            return Err(malformed("the controller before '.' is empty"));
        }
        if param.is_empty() {
            return Err(malformed("the parameter name is empty"));
        }
        let value = parse_number(Field::named("value"), value).map_err(|_| {
            malformed(&format!(
                "the value '{}' is not a finite number",
                value.trim()
            ))
        })?;
        Ok(Override {
            controller: id.parse()?,
            param: param.trim().to_string(),
            value,
        })
    }
}

/// Parse a comma-separated list of controller names (`None` or empty: the thirteen of Table 1).
pub fn parse_controller_list(list: Option<&str>) -> Result<Vec<LawId>, ConfigError> {
    parse_controller_list_or(list, ControllerId::table1())
}

/// Parse a comma-separated list of controller names, built-in ids or installed laws of one's
/// own (`None`: `default`). An empty list, an empty item and a repeated name are refused: they
/// would otherwise silently mean "the default", be skipped, or be dropped.
pub fn parse_controller_list_or(
    list: Option<&str>,
    default: &[ControllerId],
) -> Result<Vec<LawId>, ConfigError> {
    let Some(list) = list else {
        return Ok(default.iter().map(|&id| LawId::from(id)).collect());
    };
    let items = list_items(Setting::Controllers.into(), list)?;
    let mut ids: Vec<LawId> = Vec::with_capacity(items.len());
    for (k, item) in items.iter().enumerate() {
        let id: LawId = item.parse()?;
        if let Some(first) = ids.iter().position(|seen| *seen == id) {
            return Err(ConfigError::Malformed {
                what: Setting::Controllers.into(),
                text: list.to_string(),
                reason: format!(
                    "item {} of {}, '{id}', repeats item {}: give each controller once",
                    k + 1,
                    items.len(),
                    first + 1
                ),
            });
        }
        ids.push(id);
    }
    Ok(ids)
}

/// The trimmed items of a comma-separated list given for `what`; refuses an empty list and an
/// empty item (`1,,2`), naming its position.
pub fn list_items(what: Field, text: &str) -> Result<Vec<&str>, ConfigError> {
    let malformed = |reason: String| ConfigError::Malformed {
        what: what.clone(),
        text: text.to_string(),
        reason,
    };
    if text.trim().is_empty() {
        return Err(malformed("the list is empty".into()));
    }
    let items: Vec<&str> = text.split(',').map(str::trim).collect();
    if let Some(k) = items.iter().position(|s| s.is_empty()) {
        return Err(malformed(format!(
            "item {} of {} is empty",
            k + 1,
            items.len()
        )));
    }
    Ok(items)
}

/// Refuse two overrides of the same parameter of the same controller: which one should win?
pub fn check_no_repeats<C: PartialEq + std::fmt::Display>(
    overrides: &[Override<C>],
) -> Result<(), ConfigError> {
    for (k, o) in overrides.iter().enumerate() {
        if let Some(first) = overrides[..k]
            .iter()
            .find(|p| p.controller == o.controller && p.param == o.param)
        {
            return Err(ConfigError::Malformed {
                what: Setting::Override.into(),
                text: format!(
                    "{}.{}={}",
                    o.controller,
                    o.param,
                    crate::params::format_number(o.value)
                ),
                reason: format!(
                    "{}.{} is already set (to {}); give each parameter once",
                    o.controller,
                    o.param,
                    crate::params::format_number(first.value)
                ),
            });
        }
    }
    Ok(())
}

/// Build `ids` with `overrides` applied; an override naming a controller that is not in `ids`
/// is refused (it would silently do nothing).
pub fn build_controllers<I: Clone + Into<LawId>>(
    ids: &[I],
    overrides: &[Override],
) -> Result<Vec<AnyController>, ConfigError> {
    let ids: Vec<LawId> = ids.iter().cloned().map(Into::into).collect();
    if let Some(stray) = overrides.iter().find(|o| !ids.contains(&o.controller)) {
        return Err(ConfigError::Malformed {
            what: Setting::Override.into(),
            text: format!(
                "{}.{}={}",
                stray.controller,
                stray.param,
                crate::params::format_number(stray.value)
            ),
            reason: format!(
                "controller '{}' is not among the selected controllers",
                stray.controller
            ),
        });
    }
    ids.iter()
        .map(|id| {
            let mut params = id.nominal_params();
            for o in overrides.iter().filter(|o| o.controller == *id) {
                params.set(&o.param, o.value)?;
            }
            id.build(&params)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_applies_overrides() {
        let o: Override = "pd.k1=1.5".parse().unwrap();
        assert_eq!(o.controller, ControllerId::Pd);
        let built = build_controllers(&[ControllerId::Pd], &[o]).unwrap();
        assert_eq!(built[0].params().get("k1"), 1.5);
    }

    #[test]
    fn refuses_malformed_unknown_and_out_of_range() {
        assert!(matches!(
            "pd.k1".parse::<Override>(),
            Err(ConfigError::Malformed { .. })
        ));
        assert!(matches!(
            "pd.k1=abc".parse::<Override>(),
            Err(ConfigError::Malformed { .. })
        ));
        assert!(matches!(
            "xx.k1=1".parse::<Override>(),
            Err(ConfigError::UnknownController { .. })
        ));
        let bad: Override = "pd.k9=1".parse().unwrap();
        assert!(matches!(
            build_controllers(&[ControllerId::Pd], &[bad]),
            Err(ConfigError::UnknownParameter { .. })
        ));
        let negative: Override = "pd.k1=-1".parse().unwrap();
        assert!(matches!(
            build_controllers(&[ControllerId::Pd], &[negative]),
            Err(ConfigError::OutOfRange { .. })
        ));
        let stray: Override = "csmc.eps=0.3".parse().unwrap();
        assert!(build_controllers(&[ControllerId::Pd], &[stray]).is_err());
        let eps: Override = "saturation.eps=0.5".parse().unwrap();
        assert!(build_controllers(&[ControllerId::Saturation], &[eps]).is_err());
    }

    #[test]
    fn controller_lists() {
        assert_eq!(parse_controller_list(None).unwrap().len(), 13);
        assert_eq!(
            parse_controller_list(Some("pd, csmc")).unwrap(),
            vec![ControllerId::Pd, ControllerId::ContinuousSlidingMode]
        );
        assert_eq!(
            parse_controller_list(Some("pd, csmc,pd"))
                .unwrap_err()
                .to_string(),
            "malformed controllers 'pd, csmc,pd': item 3 of 3, 'pd', repeats item 1: give \
             each controller once"
        );
        assert!(parse_controller_list(Some("pd,nope")).is_err());
        for bad in ["", " ", "pd,,csmc", "pd,"] {
            let error = parse_controller_list(Some(bad)).unwrap_err().to_string();
            assert!(error.contains("empty"), "{bad}: {error}");
        }
    }

    #[test]
    fn a_parameter_set_twice_is_refused() {
        let twice: Vec<Override> = ["pd.k1=1", "pd.k2=2", "pd.k1=3"]
            .iter()
            .map(|s| s.parse().unwrap())
            .collect();
        let error = check_no_repeats(&twice).unwrap_err().to_string();
        assert!(
            error.contains("pd.k1=3") && error.contains("already set (to 1)"),
            "{error}"
        );
        assert!(check_no_repeats(&twice[..2]).is_ok());
    }
}

/// The largest `--config` file read, bytes (a file of every parameter of every law is a few KB).
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// Parse a TOML configuration of parameter overrides: one table per controller id, one key per
/// parameter (conventions §6.2), e.g.
///
/// ```toml
/// [pd]
/// k1 = 1.2
/// [lqg-fsf]
/// r = 2.0
/// ```
pub fn overrides_from_toml(text: &str) -> Result<Vec<Override>, ConfigError> {
    let malformed = |reason: String| ConfigError::Malformed {
        what: Field::named("config"),
        text: String::new(),
        reason,
    };
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        let place = e.span().map_or(String::new(), |span| {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            format!("line {line}, column {column}: ")
        });
        malformed(format!("{place}{}", e.message().trim()))
    })?;
    let mut overrides = Vec::new();
    for (id, params) in &table {
        let controller: LawId = id.parse()?;
        let params = params.as_table().ok_or_else(|| {
            malformed(format!("'{id}' must be a table of parameters, e.g. [{id}]"))
        })?;
        for (param, value) in params {
            let value = match value {
                toml::Value::Float(v) => *v,
                toml::Value::Integer(v) => *v as f64,
                other => {
                    return Err(malformed(format!(
                        "{id}.{param} must be a number, not {}",
                        other.type_str()
                    )))
                }
            };
            overrides.push(Override {
                controller: controller.clone(),
                param: param.clone(),
                value,
            });
        }
    }
    Ok(overrides)
}

#[cfg(test)]
mod config_tests {
    use super::*;

    #[test]
    fn toml_overrides() {
        let o = overrides_from_toml("[pd]\nk1 = 2\nk2 = 0.5\n[csmc]\neps = 0.3\n").unwrap();
        assert_eq!(o.len(), 3);
        let built = build_controllers(&[ControllerId::Pd, ControllerId::ContinuousSlidingMode], &o)
            .unwrap();
        assert_eq!(built[0].params().get("k1"), 2.0);
        assert_eq!(built[1].params().get("eps"), 0.3);
        assert!(overrides_from_toml("[nope]\nk1 = 1").is_err());
        assert!(overrides_from_toml("[pd]\nk1 = 'x'").is_err());
        assert!(overrides_from_toml("pd = 3").is_err());
        assert!(overrides_from_toml("[pd\n").is_err());
    }
}
