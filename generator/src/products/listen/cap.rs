//! CAP 1.2 alerts (OASIS Common Alerting Protocol, version 1.2, 2010) for alarm messages.
//!
//! No maintained Rust crate writes CAP 1.2 (the crates found read or target other versions),
//! so the small document is written here: `alert` with `identifier`, `sender`, `sent`,
//! `status`, `msgType` Alert, `scope` Restricted and its `restriction`, one `info` with
//! `category` Transport, `event`, `urgency` Immediate, `severity` (stop: Extreme, caution:
//! Severe), `certainty` Observed (the shaking was measured), `senderName`, `headline`,
//! `description`, `parameter`s (station, bridge, level, SI, p_f, sample) and an `area` naming
//! the station and bridge. Times are CAP's `dateTime` with a numeric offset and no fraction
//! (`2027-01-15T08:00:12+00:00`); the text is XML-escaped.

use std::path::PathBuf;

use firmware_core::{AlarmLevel, Message};

use super::station::Outgoing;
use crate::products::decode;

/// CAP `status`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CapStatus {
    /// Actionable by all targeted recipients.
    Actual,
    /// Only for exercise participants.
    Exercise,
    /// Technical testing only; all recipients disregard.
    Test,
}

impl CapStatus {
    fn as_str(self) -> &'static str {
        match self {
            CapStatus::Actual => "Actual",
            CapStatus::Exercise => "Exercise",
            CapStatus::Test => "Test",
        }
    }
}

/// How alerts are made and where they go.
#[derive(Debug, Clone, PartialEq)]
pub struct CapConfig {
    /// `sender`: the gateway's identifier (no spaces, commas or `<`, `&`).
    pub sender: String,
    /// `status`.
    pub status: CapStatus,
    /// One file per alert here (`IDENTIFIER.xml`); the alerts also go to MQTT when it is on.
    pub dir: Option<PathBuf>,
}

fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c => o.push(c),
        }
    }
    o
}

/// CAP `dateTime`: `YYYY-MM-DDThh:mm:ss+00:00` of `us` µs since the epoch (the second the
/// sample falls in).
pub fn cap_time(us: i128) -> String {
    let s = decode::utc_string(us.div_euclid(1_000_000) * 1_000_000);
    // YYYY-MM-DDTHH:MM:SS.000000Z -> YYYY-MM-DDTHH:MM:SS+00:00
    format!("{}+00:00", &s[..19])
}

/// The alert's identifier: sender, station, bridge, level and sample, unique per alarm.
pub fn identifier(c: &CapConfig, o: &Outgoing) -> String {
    let (level, sample) = match o.message {
        Message::Alarm { level, sample, .. } => (decode::level_name(level), sample),
        _ => ("none", decode::message_sample(&o.message)),
    };
    format!("{}_{}_{}_{level}_{sample}", c.sender, o.station, o.bridge)
}

/// The CAP 1.2 document of an alarm message (`None` for other messages, or an alarm
/// before the stream's time base).
pub fn cap_alert(c: &CapConfig, o: &Outgoing) -> Option<String> {
    let Message::Alarm {
        level,
        sample,
        si_m,
        p_f,
        ..
    } = o.message
    else {
        return None;
    };
    let utc = o.utc_us?;
    let (severity, what) = match level {
        AlarmLevel::Stop => ("Extreme", "stop"),
        AlarmLevel::Caution => ("Severe", "caution"),
        _ => return None,
    };
    let id = escape(&identifier(c, o));
    let (station, bridge) = (escape(&o.station), escape(&o.bridge));
    let sent = cap_time(utc);
    let precise = decode::utc_string(utc);
    let headline = format!("Derailment risk {what}: bridge {bridge}, station {station}");
    let description = format!(
        "The earthquake ground motion measured at station {station} gives bridge {bridge} a \
         spectrum intensity of {si_m:.4} m and a derailment probability p_f = {p_f:.4} at \
         {precise}: the {what} level is reached."
    );
    let param = |name: &str, value: &str| {
        format!(
            "    <parameter>\n      <valueName>{name}</valueName>\n      <value>{value}</value>\n    </parameter>\n"
        )
    };
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str("<alert xmlns=\"urn:oasis:names:tc:emergency:cap:1.2\">\n");
    x.push_str(&format!("  <identifier>{id}</identifier>\n"));
    x.push_str(&format!("  <sender>{}</sender>\n", escape(&c.sender)));
    x.push_str(&format!("  <sent>{sent}</sent>\n"));
    x.push_str(&format!("  <status>{}</status>\n", c.status.as_str()));
    x.push_str("  <msgType>Alert</msgType>\n");
    x.push_str("  <scope>Restricted</scope>\n");
    x.push_str("  <restriction>railway operations</restriction>\n");
    x.push_str("  <info>\n");
    x.push_str("    <category>Transport</category>\n");
    x.push_str("    <event>Earthquake derailment risk on a railway bridge</event>\n");
    x.push_str("    <urgency>Immediate</urgency>\n");
    x.push_str(&format!("    <severity>{severity}</severity>\n"));
    x.push_str("    <certainty>Observed</certainty>\n");
    x.push_str(&format!(
        "    <senderName>{}</senderName>\n",
        escape(&c.sender)
    ));
    x.push_str(&format!("    <headline>{headline}</headline>\n"));
    x.push_str(&format!("    <description>{description}</description>\n"));
    x.push_str(&param("station", &station));
    x.push_str(&param("bridge", &bridge));
    x.push_str(&param("level", what));
    x.push_str(&param("si_m", &format!("{si_m}")));
    x.push_str(&param("p_f", &format!("{p_f}")));
    x.push_str(&param("sample", &sample.to_string()));
    x.push_str(&param("utc", &precise));
    x.push_str("    <area>\n");
    x.push_str(&format!(
        "      <areaDesc>railway bridge {bridge} (station {station})</areaDesc>\n"
    ));
    x.push_str("    </area>\n");
    x.push_str("  </info>\n");
    x.push_str("</alert>\n");
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn alarm(level: AlarmLevel) -> Outgoing {
        Outgoing {
            station: "XX.BR01".into(),
            bridge: "viaduct-3".into(),
            message: Message::Alarm {
                channel: 0,
                level,
                sample: 1234,
                si_m: 0.25,
                p_f: 0.5,
            },
            // 2027-01-15T08:00:11.345678Z
            utc_us: Some(1_799_999_999_000_000 + 12_345_678),
            line: String::new(),
        }
    }

    fn cfg() -> CapConfig {
        CapConfig {
            sender: "gw-test".into(),
            status: CapStatus::Test,
            dir: None,
        }
    }

    /// The text of the first `<tag>…</tag>`.
    fn element<'a>(x: &'a str, tag: &str) -> Option<&'a str> {
        let open = format!("<{tag}>");
        let a = x.find(&open)? + open.len();
        let b = x[a..].find(&format!("</{tag}>"))?;
        Some(&x[a..a + b])
    }

    #[test]
    fn an_alarm_gives_a_cap_1_2_alert_with_every_required_element() {
        let x = cap_alert(&cfg(), &alarm(AlarmLevel::Stop)).unwrap();
        assert!(x.contains("<alert xmlns=\"urn:oasis:names:tc:emergency:cap:1.2\">"));
        // CAP 1.2 section 3.2: the required elements of alert and info, in schema order
        let order = [
            "identifier",
            "sender",
            "sent",
            "status",
            "msgType",
            "scope",
            "info",
            "category",
            "event",
            "urgency",
            "severity",
            "certainty",
        ];
        let mut at = 0;
        for t in order {
            let p = x[at..]
                .find(&format!("<{t}>"))
                .unwrap_or_else(|| panic!("<{t}> missing or out of order"));
            at += p;
        }
        assert_eq!(element(&x, "status"), Some("Test"));
        assert_eq!(element(&x, "msgType"), Some("Alert"));
        assert_eq!(element(&x, "severity"), Some("Extreme"));
        assert_eq!(element(&x, "category"), Some("Transport"));
        // a Restricted scope needs its restriction
        assert_eq!(element(&x, "scope"), Some("Restricted"));
        assert!(element(&x, "restriction").is_some());
        // dateTime with a numeric zone, no `Z`, no fraction: 1 799 999 999 s is
        // 2027-01-15T07:59:59Z, plus 12.345678 s
        assert_eq!(element(&x, "sent"), Some("2027-01-15T08:00:11+00:00"));
        // identifier and sender without spaces, commas, `<` or `&`
        let id = element(&x, "identifier").unwrap();
        assert!(!id.contains([' ', ',', '<', '&']), "{id}");
        assert!(x.contains("<valueName>bridge</valueName>\n      <value>viaduct-3</value>"));
        assert_eq!(escape("a<b>&\"'"), "a&lt;b&gt;&amp;&quot;&apos;");
        assert_eq!(
            element(
                &cap_alert(&cfg(), &alarm(AlarmLevel::Caution)).unwrap(),
                "severity"
            ),
            Some("Severe")
        );
    }

    #[test]
    fn only_alarms_with_a_time_base_give_alerts() {
        let mut o = alarm(AlarmLevel::Stop);
        o.utc_us = None;
        assert_eq!(cap_alert(&cfg(), &o), None);
        o.message = Message::EventStart { sample: 3 };
        o.utc_us = Some(0);
        assert_eq!(cap_alert(&cfg(), &o), None);
    }
}
