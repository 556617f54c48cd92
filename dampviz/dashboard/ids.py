"""Component ids of the dashboard: string constants and pattern-matching id builders, nothing else.

Automation (browser tests, benchmarks, scripts/screenshot.py) relies on these exact ids; the
docs/dashboard.md names the ones to keep.
"""

from __future__ import annotations

from dash import ALL

# --- ids that automation relies on ----------------------------------------------------------------
CLICK = "click"                       # pattern type of the click sliders
AXLE_SLIDERS = {"type": CLICK, "axle": ALL, "adjuster": ALL}      # every axle click slider
CORNER_SLIDERS = {"type": CLICK, "corner": ALL, "adjuster": ALL}  # every corner click slider
GRAPH_FRF = "graph-frf"
GRAPH_CRITERION = "graph-criterion"
GRAPH_RIG = "graph-rig"
GRAPH_DAMPER_CURVES = "graph-damper-curves"
GRAPH_HISTOGRAM = "graph-histogram"
SUMMARY_STRIP = "summary-strip"
BUTTON_EXPORT_CSV = "button-export-csv"
DOWNLOAD_SETUP = "download-setup"
UPLOAD_SETUP = "upload-setup"
UPLOAD_LOG = "upload-log"
ALERT_ERROR = "alert-error"


def click_axle(axle: str, adjuster: str) -> dict:
    """Id of an axle click slider (left and right linked)."""
    return {"type": CLICK, "axle": axle, "adjuster": adjuster}


def click_corner(corner: str, adjuster: str) -> dict:
    """Id of a per-corner click slider."""
    return {"type": CLICK, "corner": corner, "adjuster": adjuster}


READOUT = "click-readout"             # pattern type of the live text under each slider


def readout_axle(axle: str, adjuster: str) -> dict:
    return {"type": READOUT, "axle": axle, "adjuster": adjuster}


def readout_corner(corner: str, adjuster: str) -> dict:
    return {"type": READOUT, "corner": corner, "adjuster": adjuster}


DIRECT = "direct-coef"                # pattern type of the direct-mode inputs


def direct_input(axle: str, param: str) -> dict:
    """Id of a direct-mode numeric input; ``param`` is a Damper field name."""
    return {"type": DIRECT, "axle": axle, "param": param}


VEH = "vehicle-field"                 # pattern type of the vehicle panel inputs


def vehicle_input(field: str) -> dict:
    return {"type": VEH, "field": field}


# --- stores: per-user state lives only here, and only inputs (no derived numbers) ---------------
STORE_SETUP = "store-setup"           # the session: setups as Setup.to_dict + selector keys
STORE_OPTIONS = "store-options"       # road, R method, g, equivalent-linear source, rear targets
STORE_BASELINE = "store-baseline"     # the reference baseline's session or None (derived)
STORE_BASELINES = "store-baselines"   # {"A"|"B"|"C": {"session", "label"} | None}: the pins
STORE_LOG_KEY = "store-log-key"       # cache key of the uploaded log (the browser holds only it)
STORE_LOG_NAME = "store-log-name"     # this session's name of that log (the cache holds no names)
STORE_MODELS = "store-models"         # uploaded damper models / vehicles: {cache key: label}
STORE_RMAP = "store-rmap"             # what the shown R map was computed for (session, options)
#: the answer's session after a slider move, handed on to the stores after the repaint
RELAY_MOVE = "relay-move"
STORE_LAST_MOVE = "store-last-move"   # {"target", "adjuster", "step"}: the last slider move (a hint)
STORE_PENDING = "store-pending"       # a whole new session proposed by an upload (import, model)
STORE_CLICKSTEPS = "store-clicksteps" # what the CPL-per-click table was computed for
STORE_RIG_ITERATION = "store-rig-iteration"   # what the section 5.2 table was computed for
STORE_KERNELS = "store-kernels"       # True once the numba kernels are ready (warmup.py)
KERNELS_POLL = "interval-kernels"     # polls for that while a page loaded before it waits
STORE_CLIENT = "store-client"         # fixed per app: the constants and the composed reactions
                                      # that assets/dampviz.js reads (reactions.client_data)


GATE_PREFIX = "gate-"


def gate(view: str) -> str:
    """Id of a view's gate store: it holds the session, baseline and options, and is written
    (in the browser) only while the view's tab is open, so a hidden view sends no request."""
    return GATE_PREFIX + view


#: the kick store: {"view": name, "n": count}, written (in the browser) whenever the open view's
#: gate changes for any reason but a slider move, which the answer callback answers from the
#: slider itself (:mod:`dampviz.dashboard.framework`); one store for every view
KICK = "kick"


#: the sent store: {"id.property": digest} of the outputs the answers drew, every view's and the
#: strip's (written by the answer callback, read back as a State, so an unchanged output is not
#: sent again); one store for the whole page
SENT = "sent"

# --- top selectors -----------------------------------------------------------------------------------
SELECT_VEHICLE = "select-vehicle"
VEHICLE_NOTE = "vehicle-note"         # "edited in the vehicle panel: ..." under the selector
UPLOAD_VEHICLE = "upload-vehicle"
SELECT_MODEL_FRONT = "select-model-front"
SELECT_MODEL_REAR = "select-model-rear"
UPLOAD_MODEL_FRONT = "upload-model-front"
UPLOAD_MODEL_REAR = "upload-model-rear"
SELECT_ROAD = "select-road"
INPUT_ROAD_SPEED = "input-road-speed"
RADIO_R_METHOD = "radio-r-method"
RADIO_G = "radio-g"                   # gravity used by R: 9.81, or the thesis script's 9.18
INPUT_V_RMS = "input-v-rms"           # front RMS damper velocity of the Gaussian equivalent linear
INPUT_V_RMS_REAR = "input-v-rms-rear" # rear RMS damper velocity of the Gaussian equivalent linear
RADIO_EQ_SOURCE = "radio-eq-source"   # "motion" | "gaussian" | "self-consistent"
ROAD_SPEED_UNIT = "road-speed-unit"   # "km/h" | "mph" beside the speed field
TRIM_SPEED_UNIT = "trim-speed-unit"   # the same beside the log's "exclude below" field
ROAD_SPEED_NOTE = "road-speed-note"   # why the speed field is disabled (temporal roads)
BUTTON_THESIS_PRESET = "button-thesis-preset"   # thesis road, g = 9.18, thesis R method
VEHICLE_ATYPICAL = "vehicle-atypical"           # vehicle panel: inputs far from typical
VEHICLE_ATYPICAL_FLAG = "vehicle-atypical-flag" # the same, counted on the panel's summary line
SUMMARY_NOTE = "summary-note"         # the line under the summary strip (chapter 7)

# --- damper controls ---------------------------------------------------------------------------------
RADIO_MODE = "radio-mode"             # "clicks" | "direct"
CHECK_PER_CORNER = "check-per-corner"
PANEL_CLICKS = "panel-clicks"
PANEL_CORNERS = "panel-corners"
PANEL_DIRECT = "panel-direct"
DIRECT_ROWS = "direct-rows"           # the direct-mode rows: mounted only in direct mode
RADIO_DIRECT_AT = "radio-direct-at"   # "damper" | "wheel"
BUTTON_PIN = "button-pin-baseline"
BUTTON_CLEAR_PIN = "button-clear-baseline"
BUTTON_RESET = "button-reset"
BASELINE_LABEL = "baseline-label"
RADIO_BASELINE_REF = "radio-baseline-ref"   # "A" | "B" | "C": the strip's reference pin
PIN_SLOT = "button-pin-slot"          # pattern type: {"type": PIN_SLOT, "slot": "A"}
UNPIN_SLOT = "button-unpin-slot"      # pattern type: {"type": UNPIN_SLOT, "slot": "A"}
RADIO_UNITS = "radio-units"           # "si" | "imperial": every readout, axis, field, export


def pin_slot(slot: str) -> dict:
    """Id of the "pin the current setup as baseline ``slot``" button."""
    return {"type": PIN_SLOT, "slot": slot}


def unpin_slot(slot: str) -> dict:
    """Id of the "clear baseline ``slot``" button."""
    return {"type": UNPIN_SLOT, "slot": slot}
DETAILS_VEHICLE = "details-vehicle"
VEHICLE_GRID = "vehicle-grid"         # the vehicle panel's fields: mounted only while it is open
STORE_VEHICLE_OPEN = "store-vehicle-open"   # the vehicle panel is open (assets/lazygraph.js)
BUTTON_APPLY_VEHICLE = "button-apply-vehicle"

# --- views ----------------------------------------------------------------------------------------------
TABS = "tabs-views"
TAB_FRF, TAB_CRITERION, TAB_RIG, TAB_CURVES, TAB_HIST, TAB_SHEET = (
    "tab-frf", "tab-criterion", "tab-rig", "tab-curves", "tab-hist", "tab-sheet")
FRF_DOFS = "check-frf-dofs"
FRF_XSCALE = "radio-frf-xscale"
FRF_INFO = "frf-info"
CRIT_INFO = "criterion-info"
CRIT_MAP_BUTTON = "button-r-map"
GRAPH_RMAP = "graph-r-map"
CRIT_ITER_BUTTON = "button-iteration"
TABLE_ITERATION = "table-iteration"
RIG_MODE = "radio-rig-mode"
RIG_TIME_BUTTON = "button-rig-time"
RIG_TIME_OUT = "rig-time-result"
GRAPH_RIG_SWEEP = "graph-rig-sweep"
RIG_CLICKSTEPS_BUTTON = "button-rig-clicksteps"
RIG_CLICKSTEPS_OUT = "rig-clicksteps"
RIG_CLICKSTEPS_STATUS = "rig-clicksteps-status"     # stale / direct-mode note (browser side)
RIG_CLICKSTEPS_TABLE = "rig-clicksteps-table"
RIG_ITER_BUTTON = "button-rig-iteration"
RIG_ITER_OUT = "rig-iteration"
RIG_ITER_STATUS = "rig-iteration-status"
RIG_ITER_TABLE = "rig-iteration-table"
CURVES_AT = "radio-curves-at"         # "damper" | "wheel"
HIST_SOURCE = "radio-hist-source"     # "lap" | "log"
HIST_PICK = "select-hist-segment"
HIST_ZONE = "radio-hist-zone"         # "roll" | "a_lat" | "knee" | "value"
HIST_ZONE_FRONT = "input-hist-zone-front"   # typed v_zone [mm/s at the damper]
HIST_ZONE_REAR = "input-hist-zone-rear"
HIST_VERDICT = "hist-verdict"
HIST_BAND = "hist-band"                    # the verdict over road seeds (background)
HIST_BAND_POLL = "hist-band-poll"          # its poll (on while the band is computed)
HIST_INFO = "hist-info"
HIST_RESIM_BUTTON = "button-hist-resim"
HIST_RESIM = "hist-resim"
INPUT_REAR_TARGET_BUMP = "input-rear-target-ls-bump"
INPUT_REAR_TARGET_REBOUND = "input-rear-target-ls-rebound"
TABLE_SETUP = "table-setup"
SHEET_NOTES = "input-sheet-notes"
UPLOAD_LIMIT = "upload-limit"        # hidden; data-max-bytes is read by assets/upload_limit.js

# --- lap time: the strip's on-request lap time and the lap-time view ----------------------
TAB_LAPTIME = "tab-laptime"
BUTTON_LAPTIME = "button-laptime"              # "Lap time" beside the summary strip
LAPTIME_STRIP = "laptime-strip"                # the lap time and its change against the baseline
LAPTIME_STATUS = "laptime-status"              # "stale: press Lap time" (set in the browser)
STORE_LAPTIME = "store-laptime"                # what the shown lap time was computed for (inputs)
GRAPH_LAPTIME_SWEEP = "graph-laptime-sweep"
GRAPH_LAPTIME_MAP = "graph-laptime-map"
GRAPH_LAPTIME_EFF = "graph-laptime-efficiency"
LAPTIME_INFO = "laptime-info"
LAPTIME_SWEEP_ADJ = "check-laptime-sweep-adjusters"
LAPTIME_SWEEP_BUTTON = "button-laptime-sweep"
LAPTIME_SWEEP_CANCEL = "button-laptime-sweep-cancel"
LAPTIME_SWEEP_PROGRESS = "progress-laptime-sweep"
LAPTIME_SWEEP_STATUS = "laptime-sweep-status"
STORE_LAPTIME_SWEEP = "store-laptime-sweep"    # what the shown sweep was computed for (inputs)
LAPTIME_ITEM = "laptime-item"                  # the strip item (class "stale" when out of date)
LAPTIME_SWEEP_STALE = "laptime-sweep-stale"
LAPTIME_SWEEP_RUNNING = "laptime-sweep-running"   # progress bar and its label, shown while running
LAPTIME_SWEEP_LABEL = "laptime-sweep-label"

# --- real logs: channel mapping, trimming, velocity, histogram controls --------------
PANEL_LOG_MAP = "panel-log-map"                 # the channel-mapping panel (shown when needed)
BUTTON_LOG_MAP = "button-log-map"               # "Channels…": open the panel at any time
BUTTON_APPLY_LOG_MAP = "button-apply-log-map"
BUTTON_CLOSE_LOG_MAP = "button-close-log-map"
LOG_MAP_BODY = "log-map-body"                   # the panel's columns table and role controls
LOG_MAP_INFO = "log-map-info"                   # the panel's first line (file, why it opened)
LOG_MAP = "log-map"                             # pattern type: {"type": LOG_MAP, "role": R}
LOG_MAP_UNIT = "log-map-unit"
LOG_MAP_KIND = "log-map-kind"
LOG_MAP_SIGN = "log-map-sign"
STORE_LOG_MAPS = "store-log-maps"               # localStorage: {header key: mapping dict}
STORE_LOG_INSPECT = "store-log-inspect"         # the upload the panel maps: {key, header_key}
GRAPH_LOG_TIME = "graph-log-time"               # time strip; its x range limits the histograms
INPUT_TRIM_MIN_SPEED = "input-trim-min-speed"   # exclude below N km/h
STORE_TRIM = "store-trim"                       # {"t_range": [a, b] | None, "exclude": [...]}
STORE_TRIM_PROPOSAL = "store-trim-proposal"     # the stationary-car proposal (never applied)
BUTTON_TRIM_ACCEPT = "button-trim-accept"       # "exclude 30.2 s standing still?"
BUTTON_TRIM_CLEAR = "button-trim-clear"
TRIM_INFO = "trim-info"                         # "41.2 s of 75.0 s"
TRIM_NOTE = "trim-note"                         # "trim kept after re-mapping: ..."
BUTTON_VEL_CONFIRM = "button-vel-confirm"       # use a flagged velocity source anyway
LOG_MAP_FLAGS = "log-map-flags"                 # the panel's line of flagged velocity sources
RADIO_VELOCITY_METHOD = "radio-velocity-method"   # forward | central | savgol | logged
BUTTON_ZONE_MOTEC = "button-zone-motec"         # the 25 mm/s preset
INPUT_HIST_BIN_FRONT = "input-hist-bin-front"   # [mm/s at the damper]
INPUT_HIST_BIN_REAR = "input-hist-bin-rear"
INPUT_HIST_RANGE_FRONT = "input-hist-range-front"
INPUT_HIST_RANGE_REAR = "input-hist-range-rear"
# the units the six velocity fields above (v_zone, bins, ranges) show: "si" (mm/s) | "imperial"
# (in/s); written in the browser when radio-units flips and the fields are converted
STORE_HIST_FIELD_UNITS = "store-hist-field-units"
# the units the left column's direct-mode and vehicle fields show: "si" | "imperial"
STORE_PANEL_FIELD_UNITS = "store-panel-field-units"
HIST_ZONE_UNIT = "hist-zone-unit"               # the v_zone fields' unit label
HIST_BINS_UNIT = "hist-bins-unit"               # the bin fields' unit label
V_RMS_UNIT = "v-rms-unit"                       # the typed RMS velocity fields' unit label
TABLE_HIST_CORNERS = "table-hist-corners"
BUTTON_EXPORT_HIST_CSV = "button-export-hist-csv"
HIST_COMPARE = "radio-hist-compare"             # "none" | "lap" | "kept": a second source drawn
BUTTON_HIST_KEEP = "button-hist-keep-log"       # keep the log shown for comparison
HIST_KEPT_NOTE = "hist-kept-note"
STORE_LOG_COMPARE = "store-log-compare"         # {"key", "name"} of the kept log
TABLE_HIST_COMPARE = "table-hist-compare"       # the compared source's per-corner table
DOWNLOAD_HIST = "download-hist"


def log_map(kind: str, role: str) -> dict:
    """Id of a mapping-panel control: ``kind`` one of LOG_MAP, LOG_MAP_UNIT, LOG_MAP_KIND,
    LOG_MAP_SIGN; ``role`` one of dampviz.logs.MAPPING_ROLES."""
    return {"type": kind, "role": role}

# --- sessions, undo, theme, sheet exports -------------------------------------------
BUTTON_NEW_SESSION = "button-new-session"
BUTTON_SAVE_SESSION = "button-save-session"
UPLOAD_SESSION = "upload-session"
DOWNLOAD_SESSION = "download-session"
BUTTON_UNDO = "button-undo"
BUTTON_REDO = "button-redo"
TOGGLE_THEME = "toggle-theme"
SESSION_NOTE = "session-note"         # what a restore could not bring back (files to upload again)
STORE_PERSIST = "store-persist"       # sessionStorage: the tab's state, written in the browser
STORE_RESTORE = "store-restore"       # the saved state read back at page load (then validated)
STORE_THEME = "store-theme"           # localStorage: "light" | "dark"
PANEL_AXLES = "panel-axles"           # the two axle cards (hidden in per-corner mode)
BUTTON_EXPORT_XLSX = "button-export-xlsx"
DOWNLOAD_XLSX = "download-xlsx"
BUTTON_PRINT = "button-print-sheet"
STORE_BOOT = "store-boot"             # fixed; its initial call reads the tab's saved state
STORE_RESTORED = "store-restored"     # {"ok", "source", "t"}: a restore was applied (or refused)

# --- click optimiser: its tab, and the "nearest clicks" buttons of the R and rig views -
TAB_OPTIMISE = "tab-optimise"
BUTTON_OPTIMISE = "button-optimise"
BUTTON_CANCEL_OPTIMISE = "button-cancel-optimise"
BUTTON_APPLY_OPTIMUM = "button-apply-optimum"
PROGRESS_OPTIMISE = "progress-optimise"        # html.Progress: candidates of the budget
TABLE_OPTIMISE = "table-optimise"              # the top candidates
OPT_RUNNING = "optimise-running"               # progress bar and its label, shown while running
OPT_PROGRESS_LABEL = "optimise-progress-label" # evaluations and best objective so far
OPT_STATUS = "optimise-status"                 # what the last run did (or why it did not start)
OPT_STALE = "optimise-stale"                   # the sliders moved since (set in the browser)
OPT_APPLY_NOTE = "optimise-apply-note"
INPUT_OPT_W_CPL = "input-optimise-w-cpl"
INPUT_OPT_W_R = "input-optimise-w-r"
INPUT_OPT_W_LAP = "input-optimise-w-lap"
INPUT_OPT_REAR_BUMP = "input-optimise-rear-ls-bump"
INPUT_OPT_REAR_REBOUND = "input-optimise-rear-ls-rebound"
INPUT_OPT_BUDGET = "input-optimise-budget"     # max candidates
RADIO_OPT_RIG_MODE = "radio-optimise-rig-mode"
CHECK_OPT_LOCK_FRONT = "check-optimise-lock-front"   # locked adjusters of the front axle
CHECK_OPT_LOCK_REAR = "check-optimise-lock-rear"
STORE_OPT_REQUEST = "store-optimise-request"   # the validated job request (inputs + job id)
STORE_OPT_RESULT = "store-optimise-result"     # the optimum's clicks and what they are for
CRIT_NEAREST_BUTTON = "button-r-nearest-clicks"       # R view: nearest clicks to its optimum
CRIT_NEAREST_NOTE = "r-nearest-note"
RIG_NEAREST_BUTTON = "button-rig-nearest-clicks"      # rig view: nearest clicks to its optimum
RIG_NEAREST_NOTE = "rig-nearest-note"

# --- issue 26: the confirmation step of an Apply, baselines kept by the engineer ------------------
PROPOSAL_PANEL = "proposal-panel"             # the dialog: a proposed setup waiting for "Apply"
PROPOSAL_TEXT = "proposal-text"               # what is proposed, and from where
PROPOSAL_VERDICT = "proposal-verdict"         # the proposed setup's histogram verdict
RADIO_PROPOSAL_SLOT = "radio-proposal-slot"   # "none" | "A" | "B" | "C": where the old setup goes
BUTTON_PROPOSAL_APPLY = "button-proposal-apply"
BUTTON_PROPOSAL_CANCEL = "button-proposal-cancel"
# {field id: {"si", "shown", "units"}}: the SI value behind each typed velocity/speed field
# while it shows a rounded number (issue 26: a units flip never changes what a field stands for)
STORE_FIELD_SI = "store-field-si"
BUTTON_EXPORT_TIDY = "button-export-tidy-csv"   # the tidy long table beside the exact sheet
DOWNLOAD_TIDY = "download-tidy-csv"

# --- the car against the model (issue 22): the spectrum tab, the histogram tab's travel and
# lap parts, a new vehicle from a class preset and its download -------------------------------
TAB_SPECTRUM = "tab-spectrum"
GRAPH_SPECTRUM = "graph-spectrum"
SPEC_SOURCE = "spectrum-source"                # simulated lap / uploaded log
SPEC_QUANTITY = "spectrum-quantity"            # travel / velocity
SPEC_MODELS = "spectrum-models"                # half car, quarter car (checklist)
SPEC_WINDOW = "spectrum-window"                # Welch segment length [s]
SPEC_INFO = "spectrum-info"                    # what the prediction assumes, notes
TABLE_SPEC_PEAKS = "table-spectrum-peaks"      # the log's peaks beside the model's modes
GRAPH_TRAVEL = "graph-travel"                  # histogram tab: damper travel per corner
TRAVEL_REFERENCE = "travel-reference"          # static position: logged / stationary / median
TRAVEL_BIN = "travel-bin"                      # bin width [mm or in at the damper]
TABLE_TRAVEL = "table-travel"                  # per corner: range, gap, contacts, time
TRAVEL_INFO = "travel-info"
GRAPH_LAPS = "graph-laps"                      # histogram tab: per-lap histograms overlaid
LAPS_PICK = "laps-pick"                        # the laps overlaid (multi dropdown)
TABLE_LAPS = "table-laps"                      # the lap table
LAPS_INFO = "laps-info"
TRAVEL_PART = "hist-travel-part"               # the travel part's <details>
LAPS_PART = "hist-laps-part"                   # the laps part's <details>
STORE_HIST_SEEN = "store-hist-seen"            # {"travel", "laps"}: which part is on screen
SELECT_VEHICLE_PRESET = "select-vehicle-preset"  # vehicle panel: the class preset
INPUT_NEW_VEHICLE_NAME = "input-new-vehicle-name"
BUTTON_NEW_VEHICLE = "button-new-vehicle"
BUTTON_DOWNLOAD_VEHICLE = "button-download-vehicle"
DOWNLOAD_VEHICLE = "download-vehicle"

TAB_ZETA = "tab-zeta"                 # damping ratios: ζ per corner and zone, body modes
ZETA_PANEL = "zeta-panel-body"        # the tab's tables (HTML text)
TAB_HELP = "tab-help"                 # the glossary and every view's help
HELP_Q = "help-q"                     # pattern type of the "?" beside a view's title
HELP_GLOSSARY = "help-glossary"


def help_q(view: str) -> dict:
    """Id of the "?" of view ``view`` (its short name: "frf", "criterion", ...)."""
    return {"type": HELP_Q, "view": view}
BUTTON_REPORT = "button-report"         # the server-built report (self-contained HTML)
DOWNLOAD_REPORT = "download-report"
REPORT_FRAME = "report-frame"           # hidden iframe: the report the Print button prints
REPORT_STATUS = "report-status"
REPORT_PROGRESS = "report-progress"
