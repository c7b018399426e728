# Every thesis figure and table beside the project's counterpart: the one catalogue that
# `python -m plume_bringup.fidelity` reads (`--run` makes the figures from graph runs,
# `--write` writes results/FIDELITY.md). Thesis numbers are paraphrased, with the figure or
# section they come from.
#
# producers: graph runs (plume-launch, seed 1, recorded) and the figures drawn from their bags
#   (the drawing code is plume_bringup.fidelity.PRODUCERS). A run is a mission plus `set`
#   overrides (the same keys as `plume-launch --set`); `requires` lists files that must exist
#   before the producer runs (work that other parts of the project deliver).
# entries: one per thesis figure or table, in the thesis's order.
#   id: the thesis number ('18.4'; 'T18.1' for a table); thesis: where it is in the thesis;
#   what: its subject; missions; command: how ours is made; outputs: our plot(s) or table;
#   data: the files our numbers are read from (a figure's JSON written next to its PNG, or a
#   committed CSV); check: the comparison in plume_bringup.fidelity.CHECKS that measures the
#   verdict (none: not compared, with `note` saying why); requires: files without which the
#   row is pending; pending: what is pending while an output is missing.
fidelity:
  seed: 1
  producers:
    webots_line3:
      runs: [{mission: webots_line3_wide_close}]
    webots_rectangle5:
      runs: [{mission: webots_rectangle5_clusters}]
    formations:
      runs: []
    tunnel_rectangle5:
      runs: [{mission: tunnel_rectangle5_right}, {mission: tunnel_rectangle5_left},
             {mission: tunnel_rectangle5}]
    real_trial:
      requires: [results/tracer_table18_1_webots.csv]
      runs: [{mission: table18_1_rectangle5, set: {start.recipe: left}},
             {mission: table18_1_inverted_v5, set: {start.recipe: right}},
             {mission: table18_1_line3, set: {start.recipe: right}},
             {mission: table18_1_inverted_v3, set: {start.recipe: right}}]
    windless:
      runs: [{mission: windless_line3_wind}, {mission: windless_line3_still}]
    finding:
      runs: [{mission: finding_tracing_declaration}]
    heights:
      runs: [{mission: table20_1_3d, set: {world.overrides.source_height: 0.0}},
             {mission: table20_1_3d, set: {world.overrides.source_height: 0.25}},
             {mission: table20_1_3d, set: {world.overrides.source_height: 0.5}},
             {mission: table20_1_3d, set: {world.overrides.source_height: 1.0}}]
    tunnel3d:
      requires: [config/missions/tunnel3d_traverse.yaml]
      runs: [{mission: tunnel3d_traverse}]
    marine_a:
      runs: [{mission: marine_triangle_a}]

  entries:
    - id: '12.1'
      thesis: Fig 12.1 (12.1)
      what: follower behind lawnmower leaders, simple simulation (unicycles, continuous ranges)
      missions: [lawnmower_simple]
      command: python -m plume_bringup.experiments follower --quick
      outputs: [results/plots/fig12_1_unicycle.png]
      data: [results/follower.csv]
      check: follower_simple
      thesis_says: >-
        Continuous noiseless ranges: from about t = 100 s the follower holds z2 = z3 = 13 m,
        with only minute deviations entering and leaving the turns.
    - id: '12.2'
      thesis: Fig 12.2 (12.2)
      what: follower behind lawnmower leaders, full simulation (MEDUSA, acoustic ranges)
      missions: [lawnmower_full]
      command: python -m plume_bringup.experiments follower --quick
      outputs: [results/plots/fig12_2_full.png]
      data: [results/follower.csv]
      check: follower_full
      thesis_says: >-
        |delta| stays under 4 m in the turns and is generally under 1 m on the straight legs;
        epsilon stays around zero after the initial convergence.
    - id: '13.1'
      thesis: Fig 13.1 (13)
      what: follower on the right of two in-line leaders (MEDUSA trial)
      missions: [sideways]
      command: python -m plume_bringup.experiments follower --quick
      outputs: [results/plots/fig13_1_sideways.png]
      data: [results/follower.csv]
      check: follower_sideways
      thesis_says: >-
        A real MEDUSA trial with the follower beside two in-line leaders; the thesis shows
        the tracks and gives no numbers.
    - id: '18.3'
      thesis: Fig 18.3 (18.1.1)
      what: line of three in the wide plume (gamma = 1e-3), Webots replica
      missions: [webots_line3_wide_close]
      command: python -m plume_bringup.fidelity --run --only webots_line3
      outputs: [results/plots/fig18_3_wide_plume.png]
      data: [results/plots/fig18_3_wide_plume.json]
      check: wide_plume
      thesis_says: >-
        The robots start centred in the plume and close together, widen the formation, then
        trace the plume's edges to the source over 180 s with smooth tracks.
    - id: '18.4'
      thesis: Fig 18.4 (18.1.1)
      what: control outputs v and omega of the centre robot
      missions: [webots_line3_wide_close]
      command: python -m plume_bringup.fidelity --run --only webots_line3
      outputs: [results/plots/fig18_4_controls.png]
      data: [results/plots/fig18_4_controls.json]
      check: control_outputs
      thesis_says: >-
        Parked for the first 11 s; dimensionless v varies about 10 % around 1; omega is almost
        constant and steadier than v.
    - id: '18.5'
      thesis: Fig 18.5 (18.1.1)
      what: wind measurements z against the Kalman estimate theta, centre robot
      missions: [webots_line3_wide_close]
      command: python -m plume_bringup.fidelity --run --only webots_line3
      outputs: [results/plots/fig18_5_wind_kalman.png]
      data: [results/plots/fig18_5_wind_kalman.json]
      check: wind_kalman
      thesis_says: >-
        The raw wind direction is noisy; the Kalman estimate is a considerable improvement
        and a usable reference.
    - id: '18.6'
      thesis: Fig 18.6 (18.1.1)
      what: raw and max-filtered odour of a left robot (A) and the centre robot (B)
      missions: [webots_line3_wide_close]
      command: python -m plume_bringup.fidelity --run --only webots_line3
      outputs: [results/plots/fig18_6_odour.png]
      data: [results/plots/fig18_6_odour.json]
      check: odour_intermittency
      thesis_says: >-
        The centre robot reads higher; both readings vary at high frequency and amplitude
        (an intermittent plume); the 50-sample max filter helps but stays noisy.
    - id: '18.7'
      thesis: Fig 18.7 (18.1.2)
      what: max-filtered odour of the two left robots of the rectangle and their mean c_l
      missions: [webots_rectangle5_clusters]
      command: python -m plume_bringup.fidelity --run --only webots_rectangle5
      outputs: [results/plots/fig18_7_left_mean.png]
      data: [results/plots/fig18_7_left_mean.json]
      check: left_mean
      thesis_says: >-
        Over 60 s, c_l is the mean of the front-left and back-left readings and is less
        affected by single odour packets than either.
    - id: '18.8'
      thesis: Fig 18.8 (18.1.2)
      what: rectangle of five, Webots replica, standard plume (gamma = 4e-7)
      missions: [webots_rectangle5_clusters]
      command: python -m plume_bringup.fidelity --run --only webots_rectangle5
      outputs: [results/plots/fig18_8_rectangle.png]
      data: [results/plots/fig18_8_rectangle.json]
      check: rectangle_convergence
      thesis_says: >-
        Starting in two clusters on the sides of the arena, the robots reach the formation and
        the plume centre within the first 30 s, then go upwind on a nearly straight path.
    - id: '18.9'
      thesis: Fig 18.9 (18.2.1)
      what: five-node tunnel rectangle, graph edges and base distances
      missions: [tunnel_rectangle5]
      command: python -m plume_bringup.fidelity --run --only formations
      outputs: [results/plots/fig18_9_rectangle_graph.png]
      data: [results/plots/fig18_9_rectangle_graph.json]
      check: rectangle_graph
      thesis_says: >-
        Every node but the centre one ends three edges; the centre robot's position is moved
        to even out the inter-robot distances.
    - id: '18.10'
      thesis: Fig 18.10 (18.2.1)
      what: tunnel rectangle of five from the right, the left and scattered starts
      missions: [tunnel_rectangle5_right, tunnel_rectangle5_left, tunnel_rectangle5]
      command: python -m plume_bringup.fidelity --run --only tunnel_rectangle5
      outputs: [results/plots/fig18_10_tunnel_rectangle.png]
      data: [results/plots/fig18_10_tunnel_rectangle.json]
      check: tunnel_rectangle
      thesis_says: >-
        Real Khepera III trials: the robots quickly take the formation and narrow its span
        towards the source; some residual formation error from relative positioning and wind.
    - id: '18.11'
      thesis: Fig 18.11 (18.2.1)
      what: odour along the path of each robot, rectangle of five, left start (real trial)
      missions: [table18_1_rectangle5]
      command: python -m plume_bringup.fidelity --run --only real_trial
      outputs: [results/plots/fig18_11_odour_grid.png]
      data: [results/plots/fig18_11_odour_grid.json]
      requires: [results/tracer_table18_1_webots.csv]
      check: odour_grid
      thesis_says: >-
        Right-side robots read higher at first (left start); readings rise towards the source,
        most for the centre robot, and keep extreme variations.
      pending: the real-trial tunnel scenario (its Table 18.1 split writes tracer_table18_1_webots.csv)
    - id: '18.12'
      thesis: Fig 18.12 (18.2.1)
      what: filtered wind direction of each robot, rectangle of five (real trial)
      missions: [table18_1_rectangle5]
      command: python -m plume_bringup.fidelity --run --only real_trial
      outputs: [results/plots/fig18_12_wind_estimates.png]
      data: [results/plots/fig18_12_wind_estimates.json]
      requires: [results/tracer_table18_1_webots.csv]
      check: wind_estimates
      thesis_says: >-
        Even filtered, the wind estimates carry low- and high-frequency noise, and one sensor
        is biased (consistently high).
      pending: the real-trial tunnel scenario (its Table 18.1 split writes tracer_table18_1_webots.csv)
    - id: '18.13'
      thesis: Fig 18.13 (18.2.2)
      what: the alternative formations (inverted V of five, line of three, inverted V of three)
      missions: [tunnel_inverted_v5, tunnel_line3, tunnel_inverted_v3]
      command: python -m plume_bringup.fidelity --run --only formations
      outputs: [results/plots/fig18_13_formations.png]
      data: [results/plots/fig18_13_formations.json]
      check: none
      note: a diagram; ours draws the committed formation files (biases and edges)
      thesis_says: Diagrams of the three alternative formations.
    - id: '18.14'
      thesis: Fig 18.14 (18.2.2)
      what: example tunnel runs of the alternative formations (real trial)
      missions: [table18_1_inverted_v5, table18_1_line3, table18_1_inverted_v3]
      command: python -m plume_bringup.fidelity --run --only real_trial
      outputs: [results/plots/fig18_14_alternatives.png]
      data: [results/plots/fig18_14_alternatives.json]
      requires: [results/tracer_table18_1_webots.csv]
      check: alternatives
      thesis_says: >-
        One run per formation; the outcomes hardly depend on the start; each reaches the
        source (Table 18.1 gives their alpha and epsilon).
      pending: the real-trial tunnel scenario (its Table 18.1 split writes tracer_table18_1_webots.csv)
    - id: 'T18.1'
      thesis: Table 18.1 (18.2.2)
      what: movement overhead alpha and final error epsilon, four formations, three starts
      missions: [table18_1_rectangle5, table18_1_inverted_v5, table18_1_line3, table18_1_inverted_v3]
      command: python -m plume_bringup.experiments table18_1
      outputs: [results/tracer_table18_1.csv]
      data: [results/tracer_table18_1.csv]
      check: table18_1
      thesis_says: >-
        Real trials, 3 runs per formation: alpha 0.24-1.01 %, mean 0.54 +- 0.28 %; epsilon
        0.01-0.10 m, mean 0.04 +- 0.03 m.
    - id: '19.1'
      thesis: Fig 19.1 (19.3)
      what: windless controller, line of three, (a) 1 m/s wind, (b) still air
      missions: [windless_line3_wind, windless_line3_still]
      command: python -m plume_bringup.fidelity --run --only windless
      outputs: [results/plots/fig19_1_windless.png]
      data: [results/plots/fig19_1_windless.json, results/missions.csv]
      check: windless
      thesis_says: >-
        (a) more oscillation than with the wind reference, yet the source is reached; (b) in
        still air the robots first go to the left wall and turn to the source about 1 m out.
    - id: '19.2'
      thesis: Section 19.1 (no figure)
      what: plume finding with the diagonal formation, then tracing
      missions: [finding_tracing_declaration]
      command: python -m plume_bringup.fidelity --run --only finding
      outputs: [results/plots/fig19_2_finding.png]
      data: [results/plots/fig19_2_finding.json]
      check: finding
      thesis_says: >-
        A diagonal formation moves crosswind until a reading passes a threshold, then the
        team switches to the tracing formation and behaviours (described, not run).
    - id: '19.3'
      thesis: Section 19.2 (no figure)
      what: source declaration from front against back readings
      missions: [finding_tracing_declaration]
      command: python -m plume_bringup.fidelity --run --only finding
      outputs: [results/plots/fig19_3_declaration.png]
      data: [results/plots/fig19_2_finding.json]
      check: declaration
      thesis_says: >-
        Declare the source once the front robots read persistently less than the back ones,
        which happens after passing it (described, not run).
    - id: '20.1'
      thesis: Fig 20.1 (20.2)
      what: 3D controller (three ground robots and a flyer), source at 0, 0.25, 0.5 and 1 m
      missions: [table20_1_3d]
      command: python -m plume_bringup.fidelity --run --only heights
      outputs: [results/plots/fig20_1_heights.png]
      data: [results/plots/fig20_1_heights.json]
      check: heights
      thesis_says: >-
        h = 0 and 0.25 m: centred at the end, only the scale differs; h = 0.5 m: about 0.2 m
        off-centre; h = 1 m: nothing detected (under 0.1 on 0-1000), flyer at its lowest.
    - id: '20.2'
      thesis: Fig 20.2 (20.2)
      what: wind-tunnel 3D run, flyer on the traversing system, source at 0.18 m
      missions: [tunnel3d_traverse]
      command: python -m plume_bringup.fidelity --run --only tunnel3d
      outputs: [results/plots/fig20_2_tunnel3d.png]
      data: [results/plots/fig20_2_tunnel3d.json]
      requires: [config/missions/tunnel3d_traverse.yaml]
      check: tunnel3d
      thesis_says: >-
        Ground robots align with the source quickly but stray in the last 1 m (source above
        the sensors); the flyer stays low for 2 m, then climbs to about 0.42 m.
      pending: a wind-tunnel 3D mission (Khepera IV team, traversing system 0.23-0.53 m)
    - id: '20.3'
      thesis: Fig 20.3 (20.2)
      what: top and bottom robots' readings with a 250-sample moving average
      missions: [tunnel3d_traverse]
      command: python -m plume_bringup.fidelity --run --only tunnel3d
      outputs: [results/plots/fig20_3_tunnel3d_odour.png]
      data: [results/plots/fig20_2_tunnel3d.json]
      requires: [config/missions/tunnel3d_traverse.yaml]
      check: tunnel3d_odour
      thesis_says: >-
        The bottom mean tracks two thirds of the top reading; both drop near the end.
      pending: a wind-tunnel 3D mission (Khepera IV team, traversing system 0.23-0.53 m)
    - id: 'T20.1'
      thesis: Table 20.1 (20.2)
      what: mean absolute final crosswind error, 2D against 3D, five source heights
      missions: [table20_1_2d, table20_1_3d]
      command: python -m plume_bringup.experiments table20_1
      outputs: [results/tracer_table20_1.csv, results/tracer_table20_1_paired.csv]
      data: [results/tracer_table20_1.csv, results/tracer_table20_1_paired.csv]
      check: table20_1
      thesis_says: >-
        100 runs per cell; 2D 3.1/3.3/3.8/4.9/6.6 mm, 3D 2.5/2.5/2.4/3.3/5.2 mm at
        0.10-0.30 m: 3D lower at every height, by up to 36 %.
    - id: '25.3'
      thesis: Fig 25.3 (25.2)
      what: marine triangle from three starts over the freshwater plume
      missions: [marine_triangle_a, marine_triangle_b, marine_triangle_c]
      command: python -m plume_bringup.experiments part_v
      outputs: [results/plots/fig25_3_part_v.png]
      data: [results/missions.csv, results/plots/fig25_3_contraction.json]
      check: part_v_tracks
      thesis_says: >-
        The team reaches the plume from every start (time depends on the offset) and the
        leaders draw together on the final approach.
    - id: '25.4'
      thesis: Fig 25.4 (25.2)
      what: max-filtered readings of all three vehicles, start a
      missions: [marine_triangle_a]
      command: python -m plume_bringup.fidelity --run --only marine_a
      outputs: [results/plots/fig25_4_marine_odour.png]
      data: [results/plots/fig25_4_marine_odour.json]
      check: marine_odour
      thesis_says: >-
        Readings rise over the first 250 s; once centred (t = 270 s) the follower's reading
        climbs quickly while the leaders, now on the plume's edges, read low.
    - id: '25.5'
      thesis: Fig 25.5 (25.2)
      what: leaders' actual speed and heading, start a
      missions: [marine_triangle_a]
      command: python -m plume_bringup.fidelity --run --only marine_a
      outputs: [results/plots/fig25_5_leaders.png]
      data: [results/plots/fig25_5_leaders.json]
      check: leaders_speed_heading
      thesis_says: >-
        Speed almost constant after the initial convergence; headings first both off
        up-flow while centring, then moving in opposite directions as the formation scales.
    - id: '25.6'
      thesis: Fig 25.6 (25.2)
      what: follower's actual speed and heading, start a
      missions: [marine_triangle_a]
      command: python -m plume_bringup.fidelity --run --only marine_a
      outputs: [results/plots/fig25_6_follower.png]
      data: [results/plots/fig25_6_follower.json, results/plots/fig25_5_leaders.json]
      check: follower_speed_heading
      thesis_says: >-
        Less constant than the leaders (sawtooth from 2 s ranges); speed modulated as the
        leaders' spacing changes, most after t = 300 s; heading near up-flow after centring.
    - id: '26.2'
      thesis: Section 26.2 (no figure)
      what: variable-depth follower (depth reference s_v D, target range 26.2)
      missions: [marine_variable_depth]
      command: python -m plume_bringup.experiments part_v
      outputs: [results/plots/fig26_2_variable_depth.png]
      data: [results/plots/fig26_2_variable_depth.json]
      check: variable_depth
      thesis_says: Outlined only; no simulation or trial result is given.
