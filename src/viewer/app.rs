//! The window: a world that steps while you watch, the original program's keys, an inspector
//! for the creature you click, and a live census. An [`eframe::App`]; all it does each frame is
//! in [`Viewer::show`], which a test can run in a plain `egui::Context` with input of its own.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::Instant;

use eframe::egui::{self, Color32, ColorImage, Key, Pos2, Sense, Stroke, ViewportCommand};
use glam::DVec2;

use crate::base::error::{Error, Result};
use crate::io::output::write_atomic;
use crate::pictures::palette::type_colour;
use crate::pictures::scene::Scene;
use crate::viewer::camera::{Camera, Screen};
use crate::viewer::draw::{Layers, colour32, draw_world};
use crate::viewer::keys::{Action, action_of, help_lines};
use crate::viewer::session::{Session, Source, fresh_path};

/// Width of the inspector and census panel, in points.
pub const SIDE_PANEL: f32 = 310.0;

/// How `stickyfeet view` starts.
#[derive(Debug, Clone)]
pub struct ViewOptions {
    /// Steps per frame; `None`: as many as fit the frame's budget.
    pub steps_per_frame: Option<u32>,
    /// Start paused.
    pub paused: bool,
    /// Run to this step, then pause.
    pub until: Option<u64>,
    /// Once paused at `until` (or at once, if paused), save the window here and quit.
    pub screenshot: Option<PathBuf>,
    /// Where frames, worlds and creatures are written.
    pub out_dir: PathBuf,
    /// Window size in points.
    pub size: (f32, f32),
    /// Start with sensors / trails drawn.
    pub sensors: bool,
    pub trails: bool,
    /// Start with this creature selected and followed.
    pub select: Option<u64>,
}

impl Default for ViewOptions {
    fn default() -> Self {
        ViewOptions {
            steps_per_frame: None,
            paused: false,
            until: None,
            screenshot: None,
            out_dir: PathBuf::from("view"),
            size: (1280.0, 800.0),
            sensors: false,
            trails: false,
            select: None,
        }
    }
}

/// A frame asked for and not yet written: where it goes and what the window showed.
#[derive(Debug, Clone)]
struct PendingFrame {
    path: PathBuf,
    record: FrameRecord,
    then_quit: bool,
}

/// What a saved frame shows, written beside it (`frame_….json`): enough to find any world
/// point in the picture.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize, PartialEq)]
pub struct FrameRecord {
    pub step: u64,
    pub state_hash: String,
    pub creatures: usize,
    /// Physical pixels per window point.
    pub pixels_per_point: f32,
    /// The world's panel, in points: left, top, width, height.
    pub panel: [f64; 4],
    /// Where the view is centred (world units) and its points per world unit.
    pub centre: [f64; 2],
    pub scale: f64,
    pub sensors: bool,
    pub trails: bool,
    /// Mean wall time of the last (up to 60) frames, and of drawing the world in the last one,
    /// in ms.
    pub frame_ms: f64,
    pub draw_ms: f64,
    /// Steps taken per frame when the frame was asked for.
    pub steps_per_frame: u32,
}

impl FrameRecord {
    /// The pixel of the saved frame where world point `p` (in the tile the view is centred on,
    /// or any other: `p` is not wrapped) was drawn.
    pub fn pixel_of(&self, p: DVec2) -> (f64, f64) {
        let ppp = f64::from(self.pixels_per_point);
        let cx = self.panel[0] + self.panel[2] * 0.5;
        let cy = self.panel[1] + self.panel[3] * 0.5;
        let d = (p - DVec2::new(self.centre[0], self.centre[1])) * self.scale;
        ((cx + d.x) * ppp, (cy - d.y) * ppp)
    }
}

/// The viewer's state between frames.
pub struct Viewer {
    pub session: Session,
    pub camera: Camera,
    pub layers: Layers,
    pub running: bool,
    pub fast: bool,
    pub show_info: bool,
    pub show_help: bool,
    pub selected: Option<u64>,
    pub follow: bool,
    steps_per_frame: Option<u32>,
    /// Steps per frame chosen to fit the budget (when `steps_per_frame` is `None`).
    auto_steps: u32,
    until: Option<u64>,
    screenshot: Option<PathBuf>,
    out_dir: PathBuf,
    /// Messages for the status line, newest last.
    pub status: VecDeque<String>,
    /// The path typed for `r`, while its box is open.
    prompt: Option<String>,
    pending: Option<PendingFrame>,
    frames: (Sender<Arc<ColorImage>>, Receiver<Arc<ColorImage>>),
    /// The world's panel and scale as last drawn.
    last_panel: Option<(Screen, f64)>,
    /// Time the world's drawing took, last frame (ms).
    pub draw_ms: f64,
    /// Wall time of the last frames (ms), for the overlay.
    frame_ms: VecDeque<f64>,
    last_frame: Option<Instant>,
    last_fast_draw: Option<Instant>,
    /// The world as last copied for drawing, and whether it has changed since.
    scene: Option<Scene>,
    scene_stale: bool,
    /// Set once quit was asked for (the window closes).
    pub quitting: bool,
}

impl Viewer {
    pub fn new(session: Session, options: &ViewOptions) -> Viewer {
        let torus = session.torus();
        let at_until = options.until.is_some_and(|u| session.step() >= u);
        Viewer {
            session,
            camera: Camera::fit(&torus),
            layers: Layers {
                sensors: options.sensors,
                trails: options.trails,
            },
            running: !options.paused && !at_until,
            fast: false,
            show_info: true,
            show_help: false,
            selected: options.select,
            follow: options.select.is_some(),
            steps_per_frame: options.steps_per_frame,
            auto_steps: 10,
            // Already at or past it: nothing to run to.
            until: options.until.filter(|_| !at_until),
            screenshot: options.screenshot.clone(),
            out_dir: options.out_dir.clone(),
            status: VecDeque::new(),
            prompt: None,
            pending: None,
            frames: channel(),
            last_panel: None,
            draw_ms: 0.0,
            frame_ms: VecDeque::new(),
            last_frame: None,
            last_fast_draw: None,
            scene: None,
            scene_stale: true,
            quitting: false,
        }
    }

    fn say(&mut self, message: impl Into<String>) {
        let m = message.into();
        eprintln!("{m}");
        self.status.push_back(m);
        while self.status.len() > 4 {
            self.status.pop_front();
        }
    }

    /// Does what `action` asks.
    pub fn apply(&mut self, action: Action, ctx: &egui::Context) {
        match action {
            Action::RunPause => self.running = !self.running,
            Action::Step => {
                self.running = false;
                self.session.advance(1);
                self.scene_stale = true;
            }
            Action::Fast => self.fast = !self.fast,
            Action::Sensors => self.layers.sensors = !self.layers.sensors,
            Action::Trails => self.layers.trails = !self.layers.trails,
            Action::Info => self.show_info = !self.show_info,
            Action::Help => self.show_help = !self.show_help,
            Action::SaveFrame => self.ask_frame(ctx, None, false),
            Action::WriteWorld => match self.session.write_world(&self.out_dir) {
                Ok((paths, note)) => {
                    let names: Vec<String> =
                        paths.iter().map(|p| p.display().to_string()).collect();
                    self.say(format!("wrote {}", names.join(" and ")));
                    if let Some(note) = note {
                        self.say(note);
                    }
                }
                Err(e) => self.say(format!("error: {e}")),
            },
            Action::ReadCreatures => self.prompt = Some(String::new()),
            Action::Initial => match self.session.reset() {
                Ok(()) => {
                    self.selected = None;
                    self.scene_stale = true;
                    self.say(format!("back to step {}", self.session.step()));
                }
                Err(e) => self.say(format!("error: {e}")),
            },
            Action::Quit => {
                self.quitting = true;
                ctx.send_viewport_cmd(ViewportCommand::Close);
            }
            Action::Follow => self.follow = !self.follow && self.selected.is_some(),
            Action::FitView => {
                self.camera = Camera::fit(&self.session.torus());
                self.follow = false;
            }
            Action::ExportCreature => match self.selected {
                Some(id) => match self.session.export_creature(id, &self.out_dir) {
                    Ok(path) => self.say(format!("wrote {}", path.display())),
                    Err(e) => self.say(format!("error: {e}")),
                },
                None => self.say("click a creature first, then e to export it"),
            },
        }
    }

    /// Asks the window for a picture of this frame, written to `path` (default: a new
    /// `frame_step_N.png` in the output folder).
    fn ask_frame(&mut self, ctx: &egui::Context, path: Option<PathBuf>, then_quit: bool) {
        if self.pending.is_some() {
            return;
        }
        let Some((screen, scale)) = self.last_panel else {
            return;
        };
        let step = self.session.step();
        let path = match path {
            Some(p) => p,
            None => match fresh_path(&self.out_dir, &format!("frame_step_{step:010}"), "png") {
                Ok(p) => p,
                Err(e) => {
                    self.say(format!("error: {e}"));
                    return;
                }
            },
        };
        let record = FrameRecord {
            step,
            state_hash: format!("{:016x}", self.session.sim.state_hash()),
            creatures: self.session.hearts().len(),
            pixels_per_point: ctx.pixels_per_point(),
            panel: [screen.min.x, screen.min.y, screen.size.x, screen.size.y],
            centre: [self.camera.centre.x, self.camera.centre.y],
            scale,
            sensors: self.layers.sensors,
            trails: self.layers.trails,
            frame_ms: self.mean_frame_ms(),
            draw_ms: self.draw_ms,
            steps_per_frame: self.steps_per_frame.unwrap_or(self.auto_steps),
        };
        let tx = self.frames.0.clone();
        ctx.request_screenshot(move |image| {
            let _ = tx.send(image);
        });
        ctx.request_repaint();
        self.pending = Some(PendingFrame {
            path,
            record,
            then_quit,
        });
    }

    /// Writes a frame that arrived.
    fn take_frames(&mut self, ctx: &egui::Context) {
        let Ok(image) = self.frames.1.try_recv() else {
            return;
        };
        let Some(pending) = self.pending.take() else {
            return;
        };
        match save_frame(&image, &pending) {
            Ok(()) => self.say(format!(
                "wrote {} (step {})",
                pending.path.display(),
                pending.record.step
            )),
            Err(e) => self.say(format!("error: {e}")),
        }
        if pending.then_quit {
            self.apply(Action::Quit, ctx);
        }
    }

    /// How many steps this frame takes.
    fn steps_this_frame(&self) -> u32 {
        let n = self.steps_per_frame.unwrap_or(self.auto_steps);
        match self.until {
            Some(u) => n.min(
                u.saturating_sub(self.session.step())
                    .min(u64::from(u32::MAX)) as u32,
            ),
            None => n,
        }
    }

    /// One frame: input, steps, drawing.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let now = Instant::now();
        if let Some(last) = self.last_frame {
            self.frame_ms
                .push_back(now.duration_since(last).as_secs_f64() * 1e3);
            while self.frame_ms.len() > 60 {
                self.frame_ms.pop_front();
            }
        }
        self.last_frame = Some(now);
        self.take_frames(&ctx);
        self.keys(&ctx);

        if self.running {
            let n = self.steps_this_frame();
            let started = Instant::now();
            let done = self.session.advance(n);
            let took = started.elapsed().as_secs_f64();
            self.scene_stale = true;
            if self.steps_per_frame.is_none() && done > 0 {
                let budget = if self.fast { 0.2 } else { 0.012 };
                let per_step = took / done as f64;
                let fit = (budget / per_step.max(1e-9)).clamp(1.0, 200_000.0);
                // Move halfway towards what fits, so one slow frame does not swing it.
                self.auto_steps = ((f64::from(self.auto_steps) + fit) * 0.5).max(1.0) as u32;
            }
            if let Some(fault) = self.session.sim.instability().cloned() {
                self.running = false;
                self.say(format!("stopped: {fault}"));
            }
            if self.until.is_some_and(|u| self.session.step() >= u) {
                self.running = false;
                self.until = None;
            }
        }
        // `--screenshot`: once paused at `--until` and drawn at least once, save and quit.
        if !self.running
            && self.until.is_none()
            && self.pending.is_none()
            && self.last_panel.is_some()
            && let Some(path) = self.screenshot.take()
        {
            self.ask_frame(&ctx, Some(path), true);
        }

        egui::Panel::right("inspector")
            .resizable(false)
            .default_size(SIDE_PANEL)
            .show(ui, |ui| self.side_panel(ui));
        egui::CentralPanel::default()
            .frame(egui::Frame::NONE)
            .show(ui, |ui| self.world_panel(ui));
        self.prompt_window(&ctx);
        if self.running || self.pending.is_some() || self.screenshot.is_some() {
            ctx.request_repaint();
        }
    }

    fn keys(&mut self, ctx: &egui::Context) {
        if self.prompt.is_some() || ctx.egui_wants_keyboard_input() {
            return;
        }
        let pressed: Vec<Key> = ctx.input(|i| {
            i.events
                .iter()
                .filter_map(|e| match e {
                    egui::Event::Key {
                        key,
                        pressed: true,
                        repeat: false,
                        ..
                    } => Some(*key),
                    _ => None,
                })
                .collect()
        });
        for key in pressed {
            let name = match key {
                Key::Space => " ".to_string(),
                k => k.symbol_or_name().to_lowercase(),
            };
            if let Some(action) = action_of(&name) {
                self.apply(action, ctx);
            }
        }
    }

    fn world_panel(&mut self, ui: &mut egui::Ui) {
        let rect = ui.max_rect();
        let response = ui.allocate_rect(rect, Sense::click_and_drag());
        let torus = self.session.torus();
        let screen = Screen {
            min: DVec2::new(f64::from(rect.min.x), f64::from(rect.min.y)),
            size: DVec2::new(f64::from(rect.width()), f64::from(rect.height())),
        };
        if response.dragged() {
            let d = response.drag_delta();
            self.camera
                .pan(DVec2::new(f64::from(d.x), f64::from(d.y)), &torus, &screen);
            self.follow = false;
        }
        if response.hovered() {
            let (scroll, pointer) = ui.input(|i| (i.smooth_scroll_delta.y, i.pointer.hover_pos()));
            if scroll != 0.0
                && let Some(at) = pointer
            {
                let factor = (f64::from(scroll) / 200.0).exp();
                self.camera.zoom_about(
                    factor,
                    DVec2::new(f64::from(at.x), f64::from(at.y)),
                    &torus,
                    &screen,
                );
            }
        }
        if response.clicked()
            && let Some(at) = response.interact_pointer_pos()
        {
            let w = self.camera.to_world(
                DVec2::new(f64::from(at.x), f64::from(at.y)),
                &torus,
                &screen,
            );
            let w = torus.wrap(w);
            let scale = self.camera.scale(&torus, &screen);
            // Within 12 points of a heart, or 1.5 world units when zoomed in.
            let radius = (12.0 / scale).max(1.5);
            self.selected = self.session.pick(w, radius);
            if let Some(id) = self.selected {
                self.say(format!("selected creature {id}"));
            }
        }
        if self.follow
            && let Some(id) = self.selected
        {
            let hearts = self.session.hearts();
            match hearts.iter().find(|h| h.0 == id) {
                Some(&(_, h)) => self.camera.follow(h, &torus),
                None => self.follow = false,
            }
        }
        let scale = self.camera.scale(&torus, &screen);
        self.last_panel = Some((screen, scale));

        let painter = ui.painter_at(rect);
        // The world is copied again when it changed; in fast mode at most once a second, the
        // last copy drawn in between.
        let due = !self.fast
            || !self.running
            || self
                .last_fast_draw
                .is_none_or(|t| t.elapsed().as_secs_f64() > 1.0);
        if self.scene.is_none() || (self.scene_stale && due) {
            self.scene = Some(Scene::from_world(self.session.sim.world_mut()));
            self.scene_stale = false;
            if self.fast {
                self.last_fast_draw = Some(Instant::now());
            }
        }
        let started = Instant::now();
        if let Some(scene) = &self.scene {
            draw_world(
                &painter,
                rect,
                scene,
                &self.camera,
                self.layers,
                &self.session.trails,
                self.selected,
            );
        }
        self.draw_ms = started.elapsed().as_secs_f64() * 1e3;
        if self.show_info {
            self.info_overlay(&painter, rect);
        }
        if self.show_help {
            help_overlay(&painter, rect);
        }
    }

    /// Where world point `p` (not wrapped) was drawn last frame, in window points.
    pub fn screen_of(&self, p: DVec2) -> Option<DVec2> {
        let (screen, _) = self.last_panel?;
        Some(self.camera.to_screen(p, &self.session.torus(), &screen))
    }

    fn mean_frame_ms(&self) -> f64 {
        if self.frame_ms.is_empty() {
            0.0
        } else {
            self.frame_ms.iter().sum::<f64>() / self.frame_ms.len() as f64
        }
    }

    /// The info overlay's lines.
    pub fn info_lines(&self) -> Vec<String> {
        let step = self.session.step();
        let scene_creatures = self.scene.as_ref().map_or(0, |s| s.creatures.len());
        let types = self
            .scene
            .as_ref()
            .map_or(0, |s| s.types.values().filter(|t| t.alive > 0).count());
        let mode = if self.running {
            if self.fast { "fast" } else { "running" }
        } else {
            "paused"
        };
        let (sps, cps) = self.session.rates.per_second().unwrap_or((0.0, 0.0));
        let frame = self.mean_frame_ms();
        let mut lines = vec![
            format!("step {step}  ({mode})"),
            format!("{scene_creatures} creatures of {types} types"),
            format!(
                "{sps:.0} steps/s  {cps:.1} captures/s  {} captures in all",
                self.session.captures()
            ),
            format!(
                "{} steps/frame  frame {frame:.1} ms  drawing {:.1} ms",
                self.steps_per_frame.unwrap_or(self.auto_steps),
                self.draw_ms
            ),
        ];
        if let Some(fault) = self.session.sim.instability() {
            lines.push(format!("stopped: {fault}"));
        }
        lines.extend(self.status.iter().cloned());
        lines.push("h: keys".to_string());
        lines
    }

    fn info_overlay(&self, painter: &egui::Painter, rect: egui::Rect) {
        let text = self.info_lines().join("\n");
        let pos = rect.min + egui::vec2(8.0, 8.0);
        let galley = painter.layout_no_wrap(
            text,
            egui::FontId::monospace(13.0),
            Color32::from_rgb(20, 20, 20),
        );
        let bg = egui::Rect::from_min_size(pos, galley.size()).expand(5.0);
        painter.rect_filled(bg, 4.0, Color32::from_rgba_unmultiplied(255, 255, 255, 215));
        painter.galley(pos, galley, Color32::BLACK);
    }

    fn side_panel(&mut self, ui: &mut egui::Ui) {
        // Long lines wrap instead of widening the panel.
        ui.set_max_width(SIDE_PANEL - 16.0);
        ui.heading("Creature");
        match self.selected.and_then(|id| self.session.inspect(id)) {
            None => {
                if self.selected.is_some() {
                    ui.label("the selected creature is gone (captured)");
                } else {
                    ui.label("click a creature to select it");
                }
            }
            Some(c) => {
                egui::Grid::new("inspect").num_columns(2).show(ui, |ui| {
                    ui.label("creature");
                    ui.label(c.id.to_string());
                    ui.end_row();
                    ui.label("type");
                    ui.colored_label(
                        colour32(type_colour(c.species, false)),
                        format!("{} (#{})", c.type_name, c.species),
                    );
                    ui.end_row();
                    ui.label("lineage");
                    ui.add(egui::Label::new(lineage_text(&c.lineage)).wrap());
                    ui.end_row();
                    ui.label("age");
                    ui.label(format!("{} steps", c.age));
                    ui.end_row();
                    ui.label("captures");
                    ui.label(format!(
                        "{} while watched; its type {} ({} alive)",
                        c.captures, c.type_captures, c.type_alive
                    ));
                    ui.end_row();
                    ui.label("speed");
                    ui.label(format!("{:.2} per 1,000 steps (over its life)", c.speed));
                    ui.end_row();
                    if let Some(e) = c.energy {
                        ui.label("energy");
                        ui.label(format!("{e:.2}"));
                        ui.end_row();
                    }
                    ui.label("body");
                    ui.label(format!(
                        "{} points, {} segments, {} sensors",
                        c.points,
                        c.segments,
                        c.sensors.len()
                    ));
                    ui.end_row();
                });
                for s in &c.sensors {
                    ui.add(egui::Label::new(egui::RichText::new(s).small()).wrap());
                }
                if !c.mutations.is_empty() {
                    let made = format!("made by: {}", c.mutations.join("; "));
                    ui.add(egui::Label::new(egui::RichText::new(made).small()).wrap());
                }
                ui.horizontal(|ui| {
                    if ui.button("export (e)").clicked() {
                        self.apply(Action::ExportCreature, ui.ctx());
                    }
                    let follow = if self.follow {
                        "unfollow (c)"
                    } else {
                        "follow (c)"
                    };
                    if ui.button(follow).clicked() {
                        self.apply(Action::Follow, ui.ctx());
                    }
                });
            }
        }
        ui.separator();
        ui.heading("Census");
        if let Some(e) = self.session.energy() {
            ui.add(
                egui::Label::new(format!(
                    "hunters {}, food {}; hunters' mean energy {:.1}; starved {}, food regrown {}",
                    e.hunters, e.food, e.mean_hunter, e.counters.starved, e.counters.regrown
                ))
                .wrap(),
            );
        }
        if let Some(m) = self.session.mating() {
            ui.add(
                egui::Label::new(format!(
                    "children crossed {}, of a mate of their own type {}, of a lone parent {}",
                    m.crossed, m.same_type, m.alone
                ))
                .wrap(),
            );
        }
        let top = self.session.census.top(8);
        let names: Vec<(u32, String)> = {
            let scene = self.scene.as_ref();
            top.iter()
                .map(|&(t, _)| {
                    let name = scene
                        .and_then(|s| s.types.get(&t))
                        .map_or_else(|| format!("t{t}"), |i| i.name.clone());
                    (t, name)
                })
                .collect()
        };
        for ((t, n), (_, name)) in top.iter().zip(&names) {
            ui.colored_label(
                colour32(type_colour(
                    *t,
                    self.scene.as_ref().is_some_and(|s| s.is_food(*t)),
                )),
                format!("{name}: {n}"),
            );
        }
        let (rect, _) =
            ui.allocate_exact_size(egui::vec2(ui.available_width(), 140.0), Sense::hover());
        census_plot(ui.painter(), rect, self, &top);
        ui.small(format!(
            "creatures by type, a sample every {} steps",
            self.session.census.every
        ));
    }

    fn prompt_window(&mut self, ctx: &egui::Context) {
        let Some(mut text) = self.prompt.take() else {
            return;
        };
        let mut open = true;
        let mut submit = false;
        egui::Window::new("Read creatures (r)")
            .collapsible(false)
            .show(ctx, |ui| {
                ui.label("A creature file (.ron) or the original's format (.txt):");
                let edit = ui.text_edit_singleline(&mut text);
                edit.request_focus();
                if ui.input(|i| i.key_pressed(Key::Enter)) {
                    submit = true;
                }
                if ui.input(|i| i.key_pressed(Key::Escape)) {
                    open = false;
                }
                ui.horizontal(|ui| {
                    submit |= ui.button("read").clicked();
                    open &= !ui.button("cancel").clicked();
                });
            });
        if submit && !text.trim().is_empty() {
            let path = PathBuf::from(text.trim());
            match self.session.read_creatures(&path) {
                Ok((placed, failed)) => {
                    self.scene_stale = true;
                    self.say(format!(
                        "read {placed} creatures from {}{}",
                        path.display(),
                        if failed > 0 {
                            format!(" ({failed} found no free place)")
                        } else {
                            String::new()
                        }
                    ));
                }
                Err(e) => self.say(format!("error: {e}")),
            }
        } else if open {
            self.prompt = Some(text);
        }
    }
}

impl eframe::App for Viewer {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }
}

/// A type's ancestors, parent first: the nearest four, then how many more back to the founder.
fn lineage_text(lineage: &[String]) -> String {
    match lineage {
        [] => "a founder".to_string(),
        l if l.len() <= 5 => l.join(" < "),
        l => format!(
            "{} < … {} more < {}",
            l[..4].join(" < "),
            l.len() - 5,
            l[l.len() - 1]
        ),
    }
}

fn help_overlay(painter: &egui::Painter, rect: egui::Rect) {
    let text = help_lines().join("\n");
    let galley = painter.layout_no_wrap(text, egui::FontId::monospace(14.0), Color32::WHITE);
    let pos = rect.center() - galley.size() * 0.5;
    let bg = egui::Rect::from_min_size(pos, galley.size()).expand(12.0);
    painter.rect_filled(bg, 6.0, Color32::from_rgba_unmultiplied(20, 20, 30, 230));
    painter.galley(pos, galley, Color32::WHITE);
}

/// The census over time: one line per top type, creatures alive against step.
fn census_plot(painter: &egui::Painter, rect: egui::Rect, viewer: &Viewer, top: &[(u32, u64)]) {
    painter.rect_stroke(
        rect,
        2.0,
        Stroke::new(1.0, Color32::GRAY),
        egui::StrokeKind::Inside,
    );
    let samples = &viewer.session.census.samples;
    if samples.len() < 2 {
        return;
    }
    let (first, last) = (samples[0].0 as f64, samples[samples.len() - 1].0 as f64);
    let peak = samples
        .iter()
        .flat_map(|(_, c)| c.values().copied())
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let span = (last - first).max(1.0);
    for &(t, _) in top {
        let food = viewer.scene.as_ref().is_some_and(|s| s.is_food(t));
        let colour = colour32(type_colour(t, food));
        let line: Vec<Pos2> = samples
            .iter()
            .map(|(step, counts)| {
                let x = rect.min.x + rect.width() * ((*step as f64 - first) / span) as f32;
                let n = counts.get(&t).copied().unwrap_or(0) as f64;
                let y = rect.max.y - rect.height() * (n / peak) as f32;
                Pos2::new(x, y)
            })
            .collect();
        painter.add(egui::Shape::line(line, Stroke::new(1.5, colour)));
    }
}

/// Writes `image` as a PNG and its record beside it as JSON.
fn save_frame(image: &ColorImage, pending: &PendingFrame) -> Result<()> {
    let (w, h) = (image.width() as u32, image.height() as u32);
    let bytes: Vec<u8> = image.pixels().iter().flat_map(|c| c.to_array()).collect();
    let size = resvg::tiny_skia::IntSize::from_wh(w, h)
        .ok_or_else(|| Error::Usage(format!("the window gave an empty frame ({w}×{h})")))?;
    let pixmap = resvg::tiny_skia::Pixmap::from_vec(bytes, size)
        .ok_or_else(|| Error::Usage("the window's frame has the wrong size".to_string()))?;
    let png = pixmap.encode_png().map_err(|e| {
        Error::Usage(format!(
            "{}: cannot encode the frame: {e}",
            pending.path.display()
        ))
    })?;
    if let Some(dir) = pending.path.parent()
        && !dir.as_os_str().is_empty()
    {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create", e))?;
    }
    write_atomic(&pending.path, &png)?;
    let json = serde_json::to_string_pretty(&pending.record)
        .map_err(|e| Error::Usage(format!("cannot write the frame's record: {e}")))?;
    write_atomic(&pending.path.with_extension("json"), json.as_bytes())?;
    Ok(())
}

/// Opens the window on `source` and runs until it is closed.
pub fn run(source: Source, threads: usize, options: &ViewOptions) -> Result<()> {
    let session = Session::new(source, threads)?;
    let viewer = Viewer::new(session, options);
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([options.size.0, options.size.1])
            .with_title("sticky-feet"),
        // No vsync: the simulation, not the display, sets the pace.
        glow_options: eframe::egui_glow::GlowConfiguration {
            vsync: false,
            ..Default::default()
        },
        ..Default::default()
    };
    eframe::run_native(
        "sticky-feet",
        native,
        Box::new(move |_cc| Ok(Box::new(viewer))),
    )
    .map_err(|e| {
        Error::Usage(format!(
            "cannot open a window: {e} (a display is needed: on a machine without one, run under Xvfb, e.g. `xvfb-run stickyfeet view …`)"
        ))
    })
}
