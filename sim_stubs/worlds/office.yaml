# The built-in office floor, modelled on the NavA3 paper's benchmark: five areas (Meeting
# Room A, Meeting Room B, Tea Room, Workstation, Balcony) joined by a corridor, plus a
# reception, storage room, mail room and library that a search has to rule out.
# Real scale: 32 m x 11 m footprint, 325 m2 of floor, each area 20-40 m2.
# Frame: x east, y north, metres; yaw in degrees CCW. Format: docs/world-format.md.
# "Left"/"right" of a room are as seen from its corridor door looking in.
name: office
description: One office floor with five benchmark areas joined by a corridor (simulated).
defaults: {wall_height: 2.7, wall_thickness: 0.12}
overlap_tolerance: 0.02

areas:
  - id: meeting_room_a
    label: Meeting Room A
    polygon: {min: [0.0, 6.4], max: [7.5, 11.0]}
    regions:
      - {label: whiteboard end of meeting room A, polygon: {min: [0.0, 6.4], max: [3.75, 11.0]}}
      - {label: TV end of meeting room A, polygon: {min: [3.75, 6.4], max: [7.5, 11.0]}}
  - id: tea_room
    label: Tea Room
    polygon: {min: [7.5, 6.4], max: [15.5, 11.0]}
    regions:
      - {label: left side of the tea room, polygon: {min: [7.5, 6.4], max: [11.5, 11.0]}}
      - {label: right side of the tea room, polygon: {min: [11.5, 6.4], max: [15.5, 11.0]}}
  - id: mail_room
    label: Mail Room
    polygon: {min: [15.5, 6.4], max: [20.0, 11.0]}
  - id: library
    label: Library
    polygon: {min: [20.0, 6.4], max: [26.0, 11.0]}
  - id: corridor
    label: Corridor
    polygon: {min: [0.0, 4.6], max: [26.0, 6.4]}
  - id: workstation
    label: Workstation
    polygon: {min: [0.0, 0.0], max: [8.6, 4.6]}
    regions:
      - {label: window side of the workstation, polygon: {min: [0.0, 0.0], max: [8.6, 2.3]}}
      - {label: corridor side of the workstation, polygon: {min: [0.0, 2.3], max: [8.6, 4.6]}}
  - id: storage_room
    label: Storage Room
    polygon: {min: [8.6, 0.0], max: [13.0, 4.6]}
  - id: reception
    label: Reception
    polygon: {min: [13.0, 0.0], max: [20.0, 4.6]}
  - id: meeting_room_b
    label: Meeting Room B
    polygon: {min: [20.0, 0.0], max: [26.0, 4.6]}
    regions:
      - {label: window side of meeting room B, polygon: {min: [20.0, 0.0], max: [26.0, 2.3]}}
      - {label: door side of meeting room B, polygon: {min: [20.0, 2.3], max: [26.0, 4.6]}}
  - id: balcony
    label: Balcony
    polygon: {min: [26.0, 2.0], max: [32.0, 8.5]}
    regions:
      - {label: south end of the balcony, polygon: {min: [26.0, 2.0], max: [32.0, 5.25]}}
      - {label: north end of the balcony, polygon: {min: [26.0, 5.25], max: [32.0, 8.5]}}

walls:
  # Exterior. `at` is an opening's centre, in metres from the wall's `from` end.
  - id: south
    from: [0.0, 0.0]
    to: [26.0, 0.0]
    windows: [{at: 2.0, width: 1.8, height: 1.4}, {at: 5.2, width: 1.8, height: 1.4},
              {at: 16.5, width: 2.0, height: 1.4}, {at: 23.0, width: 2.0, height: 1.4}]
  - id: north
    from: [0.0, 11.0]
    to: [26.0, 11.0]
    windows: [{at: 2.5, width: 1.6}, {at: 5.5, width: 1.6}, {at: 9.5, width: 1.4},
              {at: 13.6, width: 1.0}, {at: 17.7, width: 1.4}, {at: 23.0, width: 2.0}]
  - id: west
    from: [0.0, 0.0]
    to: [0.0, 11.0]
    windows: [{at: 2.3, width: 1.6, height: 1.4}]
  - {id: east_south, from: [26.0, 0.0], to: [26.0, 2.0]}
  - {id: east_north, from: [26.0, 8.5], to: [26.0, 11.0]}
  # The balcony: a glass door and windows on the building side, a low railing outside.
  - id: balcony_facade
    from: [26.0, 2.0]
    to: [26.0, 8.5]
    doors: [{at: 3.5, width: 1.2, height: 2.2}]
    windows: [{at: 1.3, width: 1.6, sill: 1.0, height: 1.3}, {at: 5.5, width: 1.4, sill: 1.0, height: 1.3}]
  - {id: railing_south, from: [26.0, 2.0], to: [32.0, 2.0], height: 1.1, thickness: 0.08}
  - {id: railing_east, from: [32.0, 2.0], to: [32.0, 8.5], height: 1.1, thickness: 0.08}
  - {id: railing_north, from: [26.0, 8.5], to: [32.0, 8.5], height: 1.1, thickness: 0.08}
  # Corridor walls with the room doors.
  - id: corridor_south
    from: [0.0, 4.6]
    to: [26.0, 4.6]
    doors: [{at: 6.0, width: 1.0}, {at: 10.8, width: 1.0}, {at: 16.5, width: 3.0},
            {at: 22.0, width: 1.0}]
  - id: corridor_north
    from: [0.0, 6.4]
    to: [26.0, 6.4]
    doors: [{at: 5.5, width: 1.0}, {at: 11.5, width: 1.6}, {at: 17.5, width: 1.0},
            {at: 23.0, width: 1.0}]
  # Partitions between rooms.
  - {id: ws_storage, from: [8.6, 0.0], to: [8.6, 4.6]}
  - {id: storage_reception, from: [13.0, 0.0], to: [13.0, 4.6]}
  - {id: reception_meeting_b, from: [20.0, 0.0], to: [20.0, 4.6]}
  - {id: meeting_a_tea, from: [7.5, 6.4], to: [7.5, 11.0]}
  - {id: tea_mail, from: [15.5, 6.4], to: [15.5, 11.0]}
  - {id: mail_library, from: [20.0, 6.4], to: [20.0, 11.0]}

furniture:
  # Meeting Room A
  - {id: meeting_table_a, category: meeting table, pose: [3.6, 8.7, 0], size: [3.6, 1.4, 0.75], color: wood}
  - {id: chair_a1, category: chair, pose: [2.4, 7.55, 90], size: [0.5, 0.5, 0.9], color: dark grey}
  - {id: chair_a2, category: chair, pose: [3.6, 7.55, 90], size: [0.5, 0.5, 0.9], color: dark grey}
  - {id: chair_a3, category: chair, pose: [4.8, 7.55, 90], size: [0.5, 0.5, 0.9], color: dark grey}
  - {id: chair_a4, category: chair, pose: [2.4, 9.85, -90], size: [0.5, 0.5, 0.9], color: dark grey}
  - {id: chair_a5, category: chair, pose: [3.6, 9.85, -90], size: [0.5, 0.5, 0.9], color: dark grey}
  - {id: chair_a6, category: chair, pose: [4.8, 9.85, -90], size: [0.5, 0.5, 0.9], color: dark grey}
  - {id: chair_a7, category: chair, pose: [1.35, 8.7, 0], size: [0.5, 0.5, 0.9], color: dark grey}
  - {id: chair_a8, category: chair, pose: [5.85, 8.7, 180], size: [0.5, 0.5, 0.9], color: dark grey}
  - {id: tv_a, category: tv, pose: [7.38, 8.7, 0], z: 1.0, size: [0.08, 1.6, 0.95], color: black}
  - {id: whiteboard_a, category: whiteboard, pose: [0.1, 8.7, 0], z: 0.9, size: [0.05, 2.0, 1.2], color: white}
  - {id: plant_meeting_a, category: plant, shape: cylinder, pose: [0.5, 10.5, 0], size: [0.5, 0.5, 1.2], color: green}
  # Meeting Room B: a round table with five chairs
  - {id: meeting_table_b, category: meeting table, shape: cylinder, pose: [23.0, 2.2, 0], size: [1.6, 1.6, 0.74], color: white}
  - {id: chair_b1, category: chair, pose: [24.1, 2.2, 0], size: [0.5, 0.5, 0.9], color: blue}
  - {id: chair_b2, category: chair, pose: [23.34, 3.246, 72], size: [0.5, 0.5, 0.9], color: blue}
  - {id: chair_b3, category: chair, pose: [22.11, 2.846, 144], size: [0.5, 0.5, 0.9], color: blue}
  - {id: chair_b4, category: chair, pose: [22.11, 1.554, 216], size: [0.5, 0.5, 0.9], color: blue}
  - {id: chair_b5, category: chair, pose: [23.34, 1.154, 288], size: [0.5, 0.5, 0.9], color: blue}
  - {id: tv_b, category: tv, pose: [20.1, 2.3, 0], z: 1.0, size: [0.08, 1.4, 0.8], color: black}
  - {id: whiteboard_b, category: whiteboard, pose: [25.9, 1.1, 0], z: 0.9, size: [0.05, 1.6, 1.1], color: white}
  - {id: plant_meeting_b, category: plant, shape: cylinder, pose: [25.5, 4.1, 0], size: [0.45, 0.45, 1.0], color: green}
  # Tea Room: kitchen counter under the north windows, sofa corner on the left, table on the right
  - {id: tea_counter, category: kitchen counter, pose: [11.5, 10.6, 0], size: [5.0, 0.6, 0.9], color: cream}
  - {id: fridge, category: fridge, pose: [14.9, 10.5, 0], size: [0.7, 0.7, 1.8], color: white}
  - {id: water_dispenser, category: water dispenser, pose: [8.0, 10.6, 0], size: [0.35, 0.35, 1.2], color: "#9fc5e8"}
  - {id: sofa_tea, category: sofa, pose: [8.3, 8.0, 0], size: [0.9, 2.0, 0.8], color: brown}
  - {id: tea_table, category: tea table, pose: [9.5, 8.0, 0], size: [0.8, 1.2, 0.45], color: wood}
  - {id: dining_table_tea, category: table, pose: [13.0, 8.2, 0], size: [1.2, 0.8, 0.75], color: white}
  - {id: chair_tea1, category: chair, pose: [13.0, 7.45, 90], size: [0.5, 0.5, 0.9], color: orange}
  - {id: chair_tea2, category: chair, pose: [13.0, 8.95, -90], size: [0.5, 0.5, 0.9], color: orange}
  - {id: trash_bin_tea, category: trash bin, shape: cylinder, pose: [8.0, 9.6, 0], size: [0.35, 0.35, 0.6], color: grey}
  - {id: plant_tea, category: plant, shape: cylinder, pose: [15.1, 6.9, 0], size: [0.45, 0.45, 1.1], color: green}
  # Workstation: two rows of three desks
  - {id: desk_ws1, category: desk, pose: [1.6, 1.0, 0], size: [1.4, 0.7, 0.74], color: beige}
  - {id: desk_ws2, category: desk, pose: [3.4, 1.0, 0], size: [1.4, 0.7, 0.74], color: beige}
  - {id: desk_ws3, category: desk, pose: [5.2, 1.0, 0], size: [1.4, 0.7, 0.74], color: beige}
  - {id: desk_ws4, category: desk, pose: [1.6, 3.6, 0], size: [1.4, 0.7, 0.74], color: beige}
  - {id: desk_ws5, category: desk, pose: [3.4, 3.6, 0], size: [1.4, 0.7, 0.74], color: beige}
  - {id: desk_ws6, category: desk, pose: [5.2, 3.6, 0], size: [1.4, 0.7, 0.74], color: beige}
  - {id: chair_ws1, category: chair, pose: [1.6, 1.75, -90], size: [0.5, 0.5, 0.9], color: black}
  - {id: chair_ws2, category: chair, pose: [3.4, 1.75, -90], size: [0.5, 0.5, 0.9], color: black}
  - {id: chair_ws3, category: chair, pose: [5.2, 1.75, -90], size: [0.5, 0.5, 0.9], color: black}
  - {id: chair_ws4, category: chair, pose: [1.6, 2.85, 90], size: [0.5, 0.5, 0.9], color: black}
  - {id: chair_ws5, category: chair, pose: [3.4, 2.85, 90], size: [0.5, 0.5, 0.9], color: black}
  - {id: chair_ws6, category: chair, pose: [5.2, 2.85, 90], size: [0.5, 0.5, 0.9], color: black}
  - {id: printer_cabinet, category: cabinet, pose: [7.9, 3.6, 0], size: [0.6, 0.5, 0.7], color: light grey}
  - {id: plant_ws, category: plant, shape: cylinder, pose: [8.1, 0.5, 0], size: [0.5, 0.5, 1.3], color: green}
  # Balcony
  - {id: washing_machine, category: washing machine, pose: [31.4, 7.8, 0], size: [0.6, 0.6, 0.85], color: white}
  - {id: drying_rack, category: drying rack, pose: [29.5, 3.5, 0], size: [1.4, 0.6, 1.1], color: silver}
  - {id: clothes_hanger, category: clothes hanger, pose: [31.5, 4.6, 90], size: [1.0, 0.4, 1.6], color: dark grey}
  - {id: laundry_basket, category: laundry basket, shape: cylinder, pose: [28.2, 7.6, 0], size: [0.5, 0.5, 0.5], color: beige}
  - {id: chair_balcony, category: chair, pose: [27.2, 3.0, 0], size: [0.55, 0.55, 0.85], color: teal}
  - {id: table_balcony, category: table, shape: cylinder, pose: [28.0, 3.0, 0], size: [0.6, 0.6, 0.7], color: teal}
  - {id: plant_balcony_north, category: plant, shape: cylinder, pose: [26.5, 8.0, 0], size: [0.45, 0.45, 0.9], color: green}
  - {id: plant_balcony_south, category: plant, shape: cylinder, pose: [31.5, 2.5, 0], size: [0.5, 0.5, 0.8], color: green}
  # Corridor
  - {id: plant_corridor, category: plant, shape: cylinder, pose: [0.5, 5.5, 0], size: [0.4, 0.4, 1.0], color: green}
  # Reception
  - {id: reception_desk, category: reception desk, pose: [16.5, 1.6, 0], size: [2.4, 0.7, 1.05], color: wood}
  - {id: chair_reception, category: chair, pose: [16.5, 0.9, 90], size: [0.5, 0.5, 0.9], color: black}
  - {id: sofa_reception, category: sofa, pose: [14.0, 3.0, 0], size: [0.9, 1.8, 0.8], color: purple}
  - {id: plant_reception, category: plant, shape: cylinder, pose: [19.5, 0.5, 0], size: [0.5, 0.5, 1.4], color: green}
  # Storage Room
  - {id: storage_shelf, category: shelf, pose: [12.6, 2.3, 0], size: [0.5, 3.0, 2.0], color: grey}
  - {id: storage_box1, category: cardboard box, pose: [9.3, 0.6, 0], size: [0.5, 0.5, 0.4], color: "#b58b5a"}
  - {id: storage_box2, category: cardboard box, pose: [9.9, 0.6, 15], size: [0.5, 0.5, 0.4], color: "#b58b5a"}
  - {id: vacuum_cleaner, category: vacuum cleaner, pose: [9.2, 3.8, 0], size: [0.35, 0.35, 0.9], color: red}
  - {id: storage_cabinet, category: cabinet, pose: [11.0, 0.4, 0], size: [1.2, 0.5, 1.0], color: light grey}
  # Mail Room
  - {id: shredder, category: paper shredder, pose: [19.5, 10.5, 0], size: [0.4, 0.3, 0.6], color: black}
  - {id: mail_cabinet, category: mailbox cabinet, pose: [17.5, 10.6, 0], size: [1.6, 0.6, 0.9], color: silver}
  - {id: plant_mail, category: plant, shape: cylinder, pose: [16.0, 10.5, 0], size: [0.4, 0.4, 0.9], color: green}
  # Library
  - {id: bookshelf, category: bookshelf, pose: [20.3, 8.7, 0], size: [0.4, 3.0, 1.9], color: wood}
  - {id: armchair1, category: armchair, pose: [23.0, 9.5, 0], size: [0.8, 0.8, 0.9], color: red}
  - {id: armchair2, category: armchair, pose: [24.5, 9.5, 0], size: [0.8, 0.8, 0.9], color: red}
  - {id: side_table_library, category: side table, shape: cylinder, pose: [23.75, 9.5, 0], size: [0.5, 0.5, 0.55], color: wood}
  - {id: floor_lamp, category: floor lamp, shape: cylinder, pose: [25.5, 10.5, 0], size: [0.3, 0.3, 1.6], color: cream}
  - {id: plant_library, category: plant, shape: cylinder, pose: [25.5, 7.0, 0], size: [0.45, 0.45, 1.2], color: green}

objects:
  # Meeting Room A, on the meeting table near its corners (its chairs leave no room to
  # reach the middle of the table)
  - {id: cup_meeting_a, category: cup, shape: cylinder, pose: [5.3, 9.3, 0], z: 0.75, size: [0.08, 0.08, 0.1], color: white}
  - {id: laptop_meeting_a, category: laptop, pose: [2.0, 8.15, 10], z: 0.75, size: [0.34, 0.24, 0.03], color: silver}
  - {id: projector, category: projector, pose: [5.2, 8.1, 0], z: 0.75, size: [0.3, 0.25, 0.1], color: grey}
  # Meeting Room B, on the round table
  - {id: cup_meeting_b, category: cup, shape: cylinder, pose: [23.3, 2.0, 0], z: 0.74, size: [0.08, 0.08, 0.1], color: red}
  - {id: notebook_meeting_b, category: notebook, pose: [22.7, 2.4, 20], z: 0.74, size: [0.21, 0.3, 0.02], color: blue}
  - {id: conference_phone, category: conference phone, shape: cylinder, pose: [23.0, 2.6, 0], z: 0.74, size: [0.22, 0.22, 0.05], color: black}
  # Tea Room, on the counter
  - {id: coffee_machine, category: coffee machine, pose: [13.2, 10.6, 0], z: 0.9, size: [0.3, 0.4, 0.45], color: black}
  - {id: kettle, category: kettle, shape: cylinder, pose: [10.4, 10.6, 0], z: 0.9, size: [0.18, 0.18, 0.25], color: silver}
  - {id: microwave, category: microwave, pose: [11.6, 10.65, 0], z: 0.9, size: [0.5, 0.4, 0.3], color: grey}
  - {id: sink, category: sink, pose: [12.45, 10.6, 0], z: 0.9, size: [0.55, 0.45, 0.12], color: silver}
  - {id: cup_tea_window, category: cup, shape: cylinder, pose: [13.75, 10.55, 0], z: 0.9, size: [0.08, 0.08, 0.1], color: yellow}
  # Tea Room, left side: fruit on the tea table
  - {id: fruit_bowl_tea_left, category: fruit bowl, shape: cylinder, pose: [9.5, 8.2, 0], z: 0.45, size: [0.3, 0.3, 0.08], color: white}
  - {id: apple_tea_left, category: apple, shape: cylinder, pose: [9.45, 8.22, 0], z: 0.53, size: [0.08, 0.08, 0.08], color: red}
  - {id: orange_tea_left, category: orange, shape: cylinder, pose: [9.56, 8.15, 0], z: 0.53, size: [0.08, 0.08, 0.08], color: orange}
  # Tea Room, right side: the dining table
  - {id: fruit_bowl_tea_right, category: fruit bowl, shape: cylinder, pose: [13.3, 8.2, 0], z: 0.75, size: [0.3, 0.3, 0.08], color: "#e0e0e0"}
  - {id: banana_tea_right, category: banana, pose: [13.3, 8.2, 30], z: 0.83, size: [0.18, 0.05, 0.04], color: yellow}
  - {id: cup_tea_table, category: cup, shape: cylinder, pose: [12.7, 8.0, 0], z: 0.75, size: [0.08, 0.08, 0.1], color: blue}
  # Workstation, on the desks (row by the window: desks 1-3; by the corridor: 4-6)
  - {id: monitor_ws1, category: monitor, pose: [1.6, 0.85, 0], z: 0.74, size: [0.55, 0.06, 0.35], color: black}
  - {id: monitor_ws2, category: monitor, pose: [3.4, 0.85, 0], z: 0.74, size: [0.55, 0.06, 0.35], color: black}
  - {id: monitor_ws3, category: monitor, pose: [5.2, 0.85, 0], z: 0.74, size: [0.55, 0.06, 0.35], color: black}
  - {id: monitor_ws4, category: monitor, pose: [1.6, 3.75, 0], z: 0.74, size: [0.55, 0.06, 0.35], color: black}
  - {id: monitor_ws5, category: monitor, pose: [3.4, 3.75, 0], z: 0.74, size: [0.55, 0.06, 0.35], color: black}
  - {id: monitor_ws6, category: monitor, pose: [5.2, 3.75, 0], z: 0.74, size: [0.55, 0.06, 0.35], color: black}
  - {id: keyboard_ws1, category: keyboard, pose: [1.6, 1.15, 0], z: 0.74, size: [0.44, 0.14, 0.03], color: dark grey}
  - {id: keyboard_ws2, category: keyboard, pose: [3.4, 1.15, 0], z: 0.74, size: [0.44, 0.14, 0.03], color: dark grey}
  - {id: keyboard_ws3, category: keyboard, pose: [5.2, 1.15, 0], z: 0.74, size: [0.44, 0.14, 0.03], color: dark grey}
  - {id: keyboard_ws4, category: keyboard, pose: [1.6, 3.45, 0], z: 0.74, size: [0.44, 0.14, 0.03], color: dark grey}
  - {id: keyboard_ws5, category: keyboard, pose: [3.4, 3.45, 0], z: 0.74, size: [0.44, 0.14, 0.03], color: dark grey}
  - {id: keyboard_ws6, category: keyboard, pose: [5.2, 3.45, 0], z: 0.74, size: [0.44, 0.14, 0.03], color: dark grey}
  - {id: laptop_ws2, category: laptop, pose: [3.85, 1.1, 0], z: 0.74, size: [0.33, 0.23, 0.02], color: silver}
  - {id: laptop_ws4, category: laptop, pose: [2.05, 3.5, 0], z: 0.74, size: [0.33, 0.23, 0.02], color: silver}
  - {id: printer, category: printer, pose: [7.9, 3.6, 0], z: 0.7, size: [0.5, 0.45, 0.35], color: white}
  - {id: cup_ws_window, category: cup, shape: cylinder, pose: [1.1, 1.15, 0], z: 0.74, size: [0.08, 0.08, 0.1], color: green}
  - {id: cup_ws_corridor, category: cup, shape: cylinder, pose: [5.7, 3.5, 0], z: 0.74, size: [0.08, 0.08, 0.1], color: white}
  # Balcony
  - {id: cup_balcony, category: cup, shape: cylinder, pose: [28.05, 3.05, 0], z: 0.7, size: [0.08, 0.08, 0.1], color: orange}
  # Reception, on the desk
  - {id: monitor_reception, category: monitor, pose: [16.3, 1.5, 0], z: 1.05, size: [0.5, 0.06, 0.32], color: black}
  - {id: fruit_bowl_reception, category: fruit bowl, shape: cylinder, pose: [17.3, 1.6, 0], z: 1.05, size: [0.3, 0.3, 0.08], color: white}
  - {id: apple_reception, category: apple, shape: cylinder, pose: [17.3, 1.6, 0], z: 1.13, size: [0.08, 0.08, 0.08], color: green}
  # Mail Room and Library
  - {id: stationery_box, category: stationery box, pose: [17.2, 10.6, 0], z: 0.9, size: [0.3, 0.2, 0.1], color: blue}
  - {id: books_library, category: books, pose: [23.75, 9.5, 0], z: 0.55, size: [0.2, 0.25, 0.05], color: red}

spawn_areas:
  - {label: corridor, polygon: {min: [0.8, 4.9], max: [25.5, 6.1]}}
  - {label: reception floor, polygon: {min: [14.8, 2.4], max: [19.5, 4.2]}}
