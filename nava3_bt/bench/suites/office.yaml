# The office benchmark: 10 tasks in each of the five scenes of the NavA3 paper's Table 1
# (Meeting Room A, Meeting Room B, Tea Room, Workstation, Balcony). Written the way the
# paper's experts did: high-level needs, some with spatial qualifiers, and exactly one
# instance in the building that fulfils each instruction (the goal). Format: docs/bench.md.
name: office
world: office
description: five scenes x 10 tasks in the bundled simulated office
tasks:
  # Meeting Room A
  - {id: mra-01, scene: Meeting Room A, goal: projector, instruction: I want to project my slides onto the wall}
  - {id: mra-02, scene: Meeting Room A, goal: tv_a, instruction: "Switch the TV in meeting room A on, the match is starting"}
  - {id: mra-03, scene: Meeting Room A, goal: whiteboard_a, instruction: I need to sketch a flowchart for the team in meeting room A}
  - {id: mra-04, scene: Meeting Room A, goal: laptop_meeting_a, instruction: I left my laptop in meeting room A}
  - {id: mra-05, scene: Meeting Room A, goal: plant_meeting_a, instruction: The plant in meeting room A looks dry}
  - {id: mra-06, scene: Meeting Room A, goal: cup_meeting_a, instruction: Take me to the cup someone left in meeting room A}
  - {id: mra-07, scene: Meeting Room A, goal: meeting_table_a, instruction: I need the big table in meeting room A to lay the blueprints flat}
  - {id: mra-08, scene: Meeting Room A, goal: projector, instruction: "I want to watch a film on the wall, where is the projector?"}
  - {id: mra-09, scene: Meeting Room A, goal: whiteboard_a, instruction: Erase yesterday's notes from the board in meeting room A}
  - {id: mra-10, scene: Meeting Room A, goal: laptop_meeting_a, instruction: I need a computer in meeting room A to join the call}
  # Meeting Room B
  - {id: mrb-01, scene: Meeting Room B, goal: conference_phone, instruction: I have to join the conference call by phone}
  - {id: mrb-02, scene: Meeting Room B, goal: notebook_meeting_b, instruction: I left my notebook in meeting room B}
  - {id: mrb-03, scene: Meeting Room B, goal: tv_b, instruction: Switch the TV in meeting room B on}
  - {id: mrb-04, scene: Meeting Room B, goal: whiteboard_b, instruction: I want to write the agenda on the whiteboard in meeting room B}
  - {id: mrb-05, scene: Meeting Room B, goal: plant_meeting_b, instruction: Water the plant in meeting room B}
  - {id: mrb-06, scene: Meeting Room B, goal: cup_meeting_b, instruction: "My coffee cup is in meeting room B, take me there"}
  - {id: mrb-07, scene: Meeting Room B, goal: conference_phone, instruction: I have to call the client from a speakerphone}
  - {id: mrb-08, scene: Meeting Room B, goal: meeting_table_b, instruction: Find the table in meeting room B so I can set up the workshop}
  - {id: mrb-09, scene: Meeting Room B, goal: notebook_meeting_b, instruction: I need to scribble a note on paper}
  - {id: mrb-10, scene: Meeting Room B, goal: tv_b, instruction: Show the quarterly results on the screen in meeting room B}
  # Tea Room
  - {id: tea-01, scene: Tea Room, goal: coffee_machine, instruction: Make me a coffee please}
  - {id: tea-02, scene: Tea Room, goal: kettle, instruction: "I'd like to make some tea"}
  - {id: tea-03, scene: Tea Room, goal: microwave, instruction: My lunch needs warming up}
  - {id: tea-04, scene: Tea Room, goal: sink, instruction: "My hands are sticky, I want to clean them"}
  - {id: tea-05, scene: Tea Room, goal: fridge, instruction: I want a cold drink}
  - {id: tea-06, scene: Tea Room, goal: water_dispenser, instruction: "I'm thirsty"}
  - {id: tea-07, scene: Tea Room, goal: banana_tea_right, instruction: I feel like a banana}
  - {id: tea-08, scene: Tea Room, goal: cup_tea_window, instruction: Bring me to the cup by the window in the tea room}
  - {id: tea-09, scene: Tea Room, goal: orange_tea_left, instruction: I feel like having an orange}
  - {id: tea-10, scene: Tea Room, goal: trash_bin_tea, instruction: I need to throw away this wrapper}
  # Workstation
  - {id: ws-01, scene: Workstation, goal: printer, instruction: I need a paper copy of my slides}
  - {id: ws-02, scene: Workstation, goal: printer, instruction: Print the boarding pass for my flight}
  - {id: ws-03, scene: Workstation, goal: printer, instruction: I want to make photocopies of the handout}
  - {id: ws-04, scene: Workstation, goal: plant_ws, instruction: Water the plant in the workstation}
  - {id: ws-05, scene: Workstation, goal: cup_ws_window, instruction: Bring me to the cup on the window side of the workstation}
  - {id: ws-06, scene: Workstation, goal: cup_ws_corridor, instruction: My cup is on the corridor side of the workstation}
  - {id: ws-07, scene: Workstation, goal: laptop_ws2, instruction: I left my laptop on the window side of the workstation}
  - {id: ws-08, scene: Workstation, goal: laptop_ws4, instruction: Take me to the laptop on the corridor side of the workstation}
  - {id: ws-09, scene: Workstation, goal: printer, instruction: I need a scanned copy of this contract}
  - {id: ws-10, scene: Workstation, goal: printer_cabinet, instruction: Get me the cabinet beside the printer}
  # Balcony
  - {id: bal-01, scene: Balcony, goal: washing_machine, instruction: My clothes are dirty and need a wash}
  - {id: bal-02, scene: Balcony, goal: laundry_basket, instruction: "Where do I put my dirty laundry?"}
  - {id: bal-03, scene: Balcony, goal: chair_balcony, instruction: I want to sit outside in the fresh air}
  - {id: bal-04, scene: Balcony, goal: plant_balcony_north, instruction: "Water the plant at the balcony's north end"}
  - {id: bal-05, scene: Balcony, goal: plant_balcony_south, instruction: "Water the plant at the balcony's south end"}
  - {id: bal-06, scene: Balcony, goal: cup_balcony, instruction: Bring me to the cup I left on the balcony}
  - {id: bal-07, scene: Balcony, goal: table_balcony, instruction: I want to set my tea on the little table outside}
  - {id: bal-08, scene: Balcony, goal: drying_rack, instruction: Dry my wet towels in the sun}
  - {id: bal-09, scene: Balcony, goal: clothes_hanger, instruction: I need a hanger for my shirt}
  - {id: bal-10, scene: Balcony, goal: washing_machine, instruction: My gym clothes need a wash}
