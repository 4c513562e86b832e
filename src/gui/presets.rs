//! Presets: the shipped ones (embedded in the binary, so the GUI finds them from any
//! working directory), the user's own in the configuration directory (Save as…), and
//! any file by path.
//!
//! A preset is a scenario file (see the README): everything the backend runs, the CAN
//! panel's `[can]` section, and the end-of-run action as a `# gui.end_action = …`
//! comment (the scenario format has no field for it, and `adaptune run` ignores
//! comments). Loading sends the scenario through the [`Session`] (the run restarts) and
//! the `[can]` section to the [`PlantPanel`]; a file that does not parse or validate
//! shows the parser's message and changes nothing.

use super::files::{absolute, config_dir};
use super::gains_panel::{ERROR_RED, OK_GREEN, displayable};
use super::plant_panel::PlantPanel;
use super::session::Session;
use crate::backend::EndAction;
use crate::config::{ScenarioFile, scenario_from_str};
use eframe::egui;
use egui::RichText;
use std::path::{Path, PathBuf};

/// One preset shipped inside the binary.
#[derive(Debug, Clone, Copy)]
pub struct Shipped {
    /// What the dropdown shows.
    pub label: &'static str,
    pub text: &'static str,
}

/// The shipped presets, the bench default first.
pub const SHIPPED: [Shipped; 8] = [
    Shipped {
        label: "Table 2 gains, SR demand + disturbance, 1 kHz (bench default)",
        text: include_str!("../../assets/presets/table2.toml"),
    },
    Shipped {
        label: "Bench-tuned: meets the bench requirements on seeds 1-4 (adaptune tune)",
        text: include_str!("../../assets/presets/bench-tuned.toml"),
    },
    Shipped {
        label: "BERT II bench arm: friction, gearhead, EPOS drives, encoders (Table 2 gains, 1 kHz)",
        text: include_str!("../../assets/presets/bert2-bench.toml"),
    },
    Shipped {
        label: "BERT II bench arm, tuned: robust to masses ±20 % and torque scale 0.9-1.1 (adaptune tune)",
        text: include_str!("../../assets/presets/bench-arm-tuned.toml"),
    },
    Shipped {
        label: "Table 3: SR demand, no disturbance, 10 kHz",
        text: include_str!("../../assets/scenarios/table3.toml"),
    },
    Shipped {
        label: "Table 4: SR demand + disturbance, 10 kHz",
        text: include_str!("../../assets/scenarios/table4.toml"),
    },
    Shipped {
        label: "Table 5: filtered steps + disturbance, 10 kHz",
        text: include_str!("../../assets/scenarios/table5.toml"),
    },
    Shipped {
        label: "BERT II over CAN (vcan rehearsal)",
        text: include_str!("../../assets/can/bert2-vcan.toml"),
    },
];

/// The accessible name of the preset dropdown.
pub const DROPDOWN_LABEL: &str = "Preset";
/// The accessible name of the Save as… name field, and the button's label.
pub const SAVE_AS_FIELD: &str = "Preset name";
pub const SAVE_AS_LABEL: &str = "Save as…";
/// The comment line that carries the end-of-run action.
const END_ACTION_KEY: &str = "# gui.end_action = ";

fn end_action_word(a: EndAction) -> &'static str {
    match a {
        EndAction::Continue => "continue",
        EndAction::Loop => "loop",
        EndAction::Stop => "stop",
    }
}

/// The end-of-run action a preset's text names, if any.
pub fn end_action_of(text: &str) -> Option<EndAction> {
    let line = text
        .lines()
        .find_map(|l| l.trim().strip_prefix(END_ACTION_KEY))?;
    match line.trim().trim_matches('"') {
        "continue" => Some(EndAction::Continue),
        "loop" => Some(EndAction::Loop),
        "stop" => Some(EndAction::Stop),
        _ => None,
    }
}

/// The preset file for what the session runs now (the confirmed gains), with the CAN
/// panel's settings and the end action.
pub fn preset_text(session: &Session, plant: &PlantPanel) -> String {
    let mut s = session.scenario.clone();
    s.gains = session.confirmed;
    let mut file = ScenarioFile::from_scenario(&s);
    file.can = Some(plant.can.clone());
    let body =
        toml::to_string_pretty(&file).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"));
    format!(
        "# adaptune preset saved from the GUI\n{END_ACTION_KEY}\"{}\"\n{body}",
        end_action_word(session.end_action)
    )
}

/// Where a preset came from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    Shipped(usize),
    User(PathBuf),
}

/// The presets section of the side panel.
pub struct PresetsPanel {
    /// Where Save as… writes and the dropdown lists the user's presets (`None`: the
    /// platform has no configuration directory).
    pub user_dir: Option<PathBuf>,
    /// The file path field (Save and Load by path).
    pub path: String,
    /// The name field of Save as….
    pub save_as_name: String,
    /// The outcome of the last save or load.
    pub message: Option<Result<String, String>>,
    /// What was loaded last, for the dropdown's text.
    pub loaded: Option<String>,
    /// A Save as… that would replace a file, waiting for a second press.
    confirm_replace: Option<PathBuf>,
    user_presets: Vec<PathBuf>,
    scanned: bool,
}

impl Default for PresetsPanel {
    fn default() -> Self {
        Self {
            user_dir: config_dir().map(|d| d.join("presets")),
            path: String::new(),
            save_as_name: String::new(),
            message: None,
            loaded: Some(SHIPPED[0].label.to_string()),
            confirm_replace: None,
            user_presets: Vec::new(),
            scanned: false,
        }
    }
}

impl PresetsPanel {
    /// The user's presets (`*.toml` in [`Self::user_dir`]), by name.
    pub fn user_presets(&mut self) -> &[PathBuf] {
        if !self.scanned {
            self.rescan();
        }
        &self.user_presets
    }

    fn rescan(&mut self) {
        self.scanned = true;
        self.user_presets = self
            .user_dir
            .as_deref()
            .and_then(|d| std::fs::read_dir(d).ok())
            .map(|entries| {
                let mut v: Vec<PathBuf> = entries
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                    .collect();
                v.sort();
                v
            })
            .unwrap_or_default();
    }

    /// Parses, validates and sends a preset; on any error nothing changes.
    pub fn load_text(
        &mut self,
        text: &str,
        origin: &str,
        session: &mut Session,
        plant: &mut PlantPanel,
    ) -> Result<String, String> {
        let scenario = scenario_from_str(text, origin).map_err(|e| e.to_string())?;
        let can = toml::from_str::<ScenarioFile>(text)
            .ok()
            .and_then(|f| f.can);
        let name = scenario.name.clone();
        session.request_scenario(scenario)?;
        if let Some(action) = end_action_of(text) {
            session.request_end_action(action);
        }
        if let Some(can) = can {
            plant.set_can(can, &format!("the [can] section of {origin}"));
        }
        self.loaded = Some(name.clone());
        Ok(format!("loaded '{name}'; the run restarts"))
    }

    /// Loads a shipped or user preset.
    pub fn load(
        &mut self,
        source: &Source,
        session: &mut Session,
        plant: &mut PlantPanel,
    ) -> Result<String, String> {
        match source {
            Source::Shipped(i) => {
                let shipped = SHIPPED.get(*i).ok_or("no such preset")?;
                let r = self.load_text(shipped.text, shipped.label, session, plant);
                if r.is_ok() {
                    self.loaded = Some(shipped.label.to_string());
                }
                r
            }
            Source::User(path) => self.load_file(path, session, plant),
        }
    }

    /// Reads and loads a preset file.
    pub fn load_file(
        &mut self,
        path: &Path,
        session: &mut Session,
        plant: &mut PlantPanel,
    ) -> Result<String, String> {
        let text = crate::files::input::read_input(path, crate::files::input::InputKind::Scenario)
            .map_err(|e| e.to_string())?;
        self.load_text(&text, &path.display().to_string(), session, plant)
    }

    /// Writes the preset of what runs now to `path` (directories made as needed).
    pub fn save_file(
        &self,
        path: &Path,
        session: &Session,
        plant: &PlantPanel,
    ) -> Result<String, String> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        }
        crate::files::atomic::write_atomic(path, preset_text(session, plant).as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        Ok(format!("saved {}", absolute(path).display()))
    }

    /// Save as…: the user preset directory, by name. Replacing an existing preset takes
    /// a second press.
    pub fn save_as(&mut self, session: &Session, plant: &PlantPanel) -> Result<String, String> {
        let name = self
            .save_as_name
            .trim()
            .trim_end_matches(".toml")
            .to_string();
        if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') {
            return Err("give the preset a name (letters, digits, - and _; no /)".into());
        }
        let dir = self
            .user_dir
            .clone()
            .ok_or("this platform has no configuration directory: save by path instead")?;
        let path = dir.join(format!("{name}.toml"));
        if path.exists() && self.confirm_replace.as_ref() != Some(&path) {
            self.confirm_replace = Some(path.clone());
            return Err(format!(
                "{} exists: press {SAVE_AS_LABEL} again to replace it",
                absolute(&path).display()
            ));
        }
        self.confirm_replace = None;
        let r = self.save_file(&path, session, plant);
        self.scanned = false;
        r
    }

    /// The section: the dropdown, Save as…, and save/load by path.
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &mut Session, plant: &mut PlantPanel) {
        ui.label(RichText::new("Presets").strong());
        let mut chosen = None;
        let shown = self
            .loaded
            .clone()
            .unwrap_or_else(|| "choose a preset".into());
        ui.horizontal(|ui| {
            let l = ui.label(DROPDOWN_LABEL);
            egui::ComboBox::from_id_salt("preset-dropdown")
                .selected_text(RichText::new(displayable(&shown)).small())
                .width(ui.available_width() - 8.0)
                .truncate()
                .show_ui(ui, |ui| {
                    for (i, s) in SHIPPED.iter().enumerate() {
                        if ui.selectable_label(false, s.label).clicked() {
                            chosen = Some(Source::Shipped(i));
                        }
                    }
                    let user = self.user_presets().to_vec();
                    if !user.is_empty() {
                        ui.separator();
                    }
                    for p in user {
                        let name = p
                            .file_stem()
                            .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
                        if ui
                            .selectable_label(false, format!("yours: {name}"))
                            .on_hover_text(absolute(&p).display().to_string())
                            .clicked()
                        {
                            chosen = Some(Source::User(p));
                        }
                    }
                })
                .response
                .labelled_by(l.id)
                .on_hover_text("Shipped presets, and yours (made with Save as…)");
        });
        if let Some(source) = chosen {
            self.message = Some(self.load(&source, session, plant));
        }
        ui.horizontal(|ui| {
            ui.add(
                egui::TextEdit::singleline(&mut self.save_as_name)
                    .desired_width(150.0)
                    .hint_text("name"),
            )
            .accessible_name(SAVE_AS_FIELD);
            let dir = self
                .user_dir
                .as_ref()
                .map_or_else(|| "nowhere".into(), |d| absolute(d).display().to_string());
            if ui
                .button(SAVE_AS_LABEL)
                .on_hover_text(format!("Save what runs now as a preset of yours in {dir}"))
                .clicked()
            {
                self.message = Some(self.save_as(session, plant));
            }
        });
        ui.horizontal(|ui| {
            ui.add(
                egui::TextEdit::singleline(&mut self.path)
                    .desired_width(150.0)
                    .hint_text("or a file: path/preset.toml"),
            )
            .accessible_name("Preset path");
            let path = PathBuf::from(self.path.trim());
            if ui.button("Save").clicked() {
                self.message = Some(if self.path.trim().is_empty() {
                    Err("type a file path first".into())
                } else {
                    self.save_file(&path, session, plant)
                });
            }
            if ui.button("Load").clicked() {
                self.message = Some(if self.path.trim().is_empty() {
                    Err("type a file path first".into())
                } else {
                    self.load_file(&path, session, plant)
                });
            }
        });
        match &self.message {
            Some(Ok(text)) => {
                ui.colored_label(OK_GREEN, RichText::new(displayable(text)).small());
            }
            Some(Err(text)) => {
                ui.colored_label(ERROR_RED, RichText::new(displayable(text)).small());
            }
            None => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_preset_parses_and_validates() {
        for s in SHIPPED {
            scenario_from_str(s.text, s.label).unwrap_or_else(|e| panic!("{}: {e}", s.label));
        }
    }

    #[test]
    fn the_end_action_comes_back_from_its_comment() {
        assert_eq!(
            end_action_of("# x\n# gui.end_action = \"loop\"\nname = \"a\"\n"),
            Some(EndAction::Loop)
        );
        assert_eq!(end_action_of("name = \"a\"\n"), None);
    }
}
