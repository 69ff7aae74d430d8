# Human-written knowledge of everyday indoor objects for the offline Reasoning-VLM:
# what need each serves and where it is usually found. Written for offices and homes in
# general, not for any one world. `kinds` are more specific objects that count as it.
objects:
  - name: coffee machine
    also: [coffee maker, espresso machine]
    needs: [a cup of coffee, drink coffee, espresso, latte, cappuccino, need caffeine, wake up, sleepy, tired]
    rooms: [tea room, pantry, kitchen, break room, cafeteria]
  - name: kettle
    also: [electric kettle]
    needs: [a cup of tea, make tea, boil water, hot water, instant noodles]
    rooms: [tea room, pantry, kitchen]
  - name: water dispenser
    also: [water cooler, water fountain]
    needs: [thirsty, drink water, a glass of water, refill my bottle, fill my water bottle]
    rooms: [tea room, pantry, kitchen, corridor]
  - name: fridge
    also: [refrigerator]
    needs: [cold drink, keep food cold, store my lunch, chill, soda, milk, ice]
    rooms: [tea room, pantry, kitchen]
  - name: microwave
    also: [microwave oven]
    needs: [heat up my lunch, warm up food, reheat, warm my meal, popcorn]
    rooms: [tea room, pantry, kitchen]
  - name: sink
    also: [basin, tap]
    needs: [wash my hands, wash the dishes, rinse, clean the mug, wash up]
    rooms: [tea room, pantry, kitchen, bathroom]
  - name: cup
    also: [mug, glass]
    needs: [something to drink from, pour a drink, a cup]
    rooms: [tea room, pantry, kitchen, meeting room, workstation]
  - name: fruit
    also: [fruits]
    kinds: [apple, orange, banana]
    needs: [eat fruit, healthy snack, hungry, something sweet, vitamins]
    rooms: [tea room, pantry, kitchen, reception]
  - name: apple
    needs: [eat an apple]
    rooms: [tea room, kitchen]
  - name: orange
    needs: [eat an orange, fresh juice]
    rooms: [tea room, kitchen]
  - name: banana
    needs: [eat a banana]
    rooms: [tea room, kitchen]
  - name: fruit bowl
    kinds: [bowl]
    needs: [where the fruit is]
    rooms: [tea room, kitchen, reception]
  - name: sofa
    also: [couch]
    needs: [sit down and relax, take a nap, lie down, rest my legs, relax]
    rooms: [tea room, lounge, living room, reception]
  - name: tea table
    also: [coffee table]
    needs: [put my tea down]
    rooms: [tea room, lounge, living room]
  - name: table
    also: [dining table]
    needs: [eat my lunch at a table, somewhere to eat, put this down]
    rooms: [tea room, kitchen, dining room, balcony]
  - name: meeting table
    also: [conference table]
    needs: [hold a meeting, discuss with the team, spread out the documents]
    rooms: [meeting room, conference room]
  - name: chair
    also: [seat, stool]
    needs: [sit down, somewhere to sit, a seat]
    rooms: [meeting room, workstation, tea room, balcony]
  - name: armchair
    needs: [sit comfortably and read, a comfortable seat]
    rooms: [library, lounge, living room]
  - name: tv
    also: [television, screen, display]
    needs: [watch the news, show the slides on the big screen, screen sharing, video call, watch tv]
    rooms: [meeting room, conference room, living room]
  - name: whiteboard
    also: [white board, board]
    needs: [draw a diagram, write down ideas, brainstorm, sketch the plan, write on the board]
    rooms: [meeting room, conference room]
  - name: projector
    needs: [project the presentation, show slides]
    rooms: [meeting room, conference room]
  - name: conference phone
    also: [speakerphone]
    needs: [dial into the call, conference call, phone meeting]
    rooms: [meeting room, conference room]
  - name: notebook
    also: [notepad]
    needs: [take notes on paper, jot something down]
    rooms: [meeting room, workstation]
  - name: laptop
    also: [notebook computer]
    needs: [check my email, browse the web, work on the go, my computer]
    rooms: [workstation, meeting room, office]
  - name: monitor
    also: [computer screen]
    needs: [a bigger screen, second display, look at the code]
    rooms: [workstation, office]
  - name: keyboard
    needs: [type a document, typing]
    rooms: [workstation, office]
  - name: desk
    also: [work desk, office desk]
    needs: [somewhere to work, sit and work, write at a desk]
    rooms: [workstation, office]
  - name: printer
    also: [copier, photocopier]
    needs: [print my slides, print a document, print, make copies, photocopy, print the report, scan a document]
    rooms: [workstation, office, copy room]
  - name: paper shredder
    also: [shredder]
    needs: [shred confidential papers, destroy documents]
    rooms: [mail room, copy room, office]
  - name: mailbox cabinet
    also: [mailbox, mail slot, pigeonholes]
    needs: [pick up my mail, check my post, collect a letter, parcel]
    rooms: [mail room, reception]
  - name: stationery box
    also: [stationery, office supplies]
    needs: [a pen, sticky notes, stapler, paper clips, office supplies]
    rooms: [mail room, copy room, workstation]
  - name: plant
    also: [house plant, potted plant, flower pot]
    needs: [water the plants, something green, fresh air]
    rooms: [balcony, corridor, reception, meeting room, workstation, living room]
  - name: washing machine
    also: [washer, laundry machine]
    needs: [wash my clothes, do the laundry, dirty clothes, wash the towels]
    rooms: [balcony, laundry room, bathroom, utility room]
  - name: drying rack
    also: [clothes drying rack, airer]
    needs: [dry the laundry, dry my clothes, hang the wet clothes]
    rooms: [balcony, laundry room]
  - name: clothes hanger
    also: [hanger, coat hanger, clothes rail]
    needs: [hang out the clothes, hang up my coat, hang my jacket, hang the clothes]
    rooms: [balcony, bedroom, corridor, laundry room]
  - name: laundry basket
    also: [hamper]
    needs: [put the dirty laundry somewhere, collect the laundry]
    rooms: [balcony, laundry room, bathroom, bedroom]
  - name: trash bin
    also: [garbage can, bin, wastebasket, rubbish bin]
    needs: [throw this away, throw away the rubbish, dispose of trash, litter]
    rooms: [tea room, kitchen, workstation, corridor]
  - name: shelf
    also: [shelving unit, rack]
    needs: [store the boxes, put the supplies away]
    rooms: [storage room, kitchen, living room]
  - name: bookshelf
    also: [bookcase]
    needs: [borrow a book, find a book, put the book back]
    rooms: [library, living room, study]
  - name: books
    also: [book]
    needs: [something to read, read a book]
    rooms: [library, living room, bedroom]
  - name: floor lamp
    also: [lamp, reading lamp]
    needs: [more light to read, it is too dark, turn on the light]
    rooms: [library, living room, bedroom]
  - name: vacuum cleaner
    also: [vacuum, hoover]
    needs: [clean the floor, vacuum the carpet, crumbs on the floor]
    rooms: [storage room, utility room]
  - name: cardboard box
    also: [box, boxes]
    needs: [pack my things, a box to carry stuff, ship a package]
    rooms: [storage room, mail room]
  - name: cabinet
    also: [cupboard, filing cabinet]
    needs: [file the documents, store my files]
    rooms: [storage room, workstation, office]
  - name: reception desk
    also: [front desk]
    needs: [check in a visitor, ask the receptionist, sign in]
    rooms: [reception, lobby]
  - name: window
    needs: [look outside, open the window, see the view]
    rooms: [balcony, meeting room, workstation]
  - name: toilet
    needs: [use the restroom, go to the bathroom, toilet]
    rooms: [bathroom, restroom]
  - name: bed
    needs: [go to sleep, take a nap in bed, sleep]
    rooms: [bedroom]
  - name: toaster
    needs: [make toast, toast some bread]
    rooms: [kitchen, pantry]
  - name: stove
    also: [stove burner, cooker, hob]
    needs: [cook dinner, fry an egg, boil pasta]
    rooms: [kitchen]
  - name: bathtub
    also: [bath]
    needs: [take a bath]
    rooms: [bathroom]
  - name: towel
    needs: [dry my hands, dry off after a shower]
    rooms: [bathroom]
