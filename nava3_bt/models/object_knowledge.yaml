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
    also: [hamper, laundry hamper]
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
  - name: towel holder
    also: [towel rail, towel rack, towel bar]
    needs: [hang up my towel, somewhere to hang the bath towel]
    rooms: [bathroom]
  # Household objects (AI2-THOR's vocabulary among them)
  - name: alarm clock
    also: [clock]
    needs: [wake me up in the morning, set an alarm, know the time]
    rooms: [bedroom]
  - name: aluminum foil
    also: [tin foil, foil]
    needs: [cover the food, wrap food, keep food fresh, line a baking tray]
    rooms: [kitchen]
  - name: baseball bat
    also: [bat]
    needs: [play baseball, batting practice, hit a ball]
    rooms: [bedroom]
  - name: basketball
    also: [basket ball, ball]
    needs: [play basketball, shoot some hoops, play ball]
    rooms: [bedroom, living room]
  - name: boots
    also: [shoes]
    needs: [go out in the rain, walk in the snow, put my shoes on]
    rooms: [living room, bedroom, corridor]
  - name: bottle
    also: [water bottle]
    needs: [something to drink, carry water, a drink]
    rooms: [kitchen]
  - name: bowl
    needs: [eat soup, eat cereal, mix ingredients, serve a dish]
    rooms: [kitchen, dining room]
  - name: bread
    also: [loaf]
    needs: [make a sandwich, something to eat for breakfast, make toast]
    rooms: [kitchen]
  - name: butter knife
    needs: [spread butter, spread jam on bread]
    rooms: [kitchen]
  - name: cd
    also: [compact disc, disc]
    needs: [listen to an album, play music, music disc]
    rooms: [bedroom, living room]
  - name: candle
    needs: [romantic light, a nice scent, light in a power cut, relaxing atmosphere]
    rooms: [living room, bathroom]
  - name: cell phone
    also: [phone, mobile phone, smartphone]
    needs: [call someone, send a text message, make a phone call, check my messages]
    rooms: [bedroom, living room]
  - name: cloth
    also: [rag, towel cloth]
    needs: [wipe the table, dust the shelves, wipe up a spill, polish]
    rooms: [bathroom, kitchen]
  - name: clothes dryer
    also: [dryer, tumble dryer]
    needs: [dry the wet laundry, dry clothes quickly]
    rooms: [laundry room, bathroom]
  - name: counter top
    also: [countertop, worktop, kitchen counter]
    needs: [a surface to prepare food, chop on the counter]
    rooms: [kitchen, tea room]
  - name: credit card
    also: [bank card, card]
    needs: [pay for something, buy online, pay the bill]
    rooms: [living room, bedroom]
  - name: desk lamp
    needs: [light for my desk, read at the desk, light to study]
    rooms: [bedroom, living room, workstation]
  - name: desktop
    also: [desktop computer, computer, pc]
    needs: [use the computer, play computer games, check my email]
    rooms: [bedroom, workstation, office]
  - name: dish sponge
    also: [sponge, scourer]
    needs: [wash the dishes, scrub a pan, clean the dishes]
    rooms: [kitchen]
  - name: dog bed
    also: [pet bed]
    needs: [a place for the dog to sleep, the dog is tired]
    rooms: [living room, bedroom]
  - name: dresser
    also: [chest of drawers, wardrobe]
    needs: [put away my clothes, get dressed, a clean shirt]
    rooms: [bedroom]
  - name: dumbbell
    also: [weights]
    needs: [work out, exercise my arms, strength training, lift weights]
    rooms: [bedroom]
  - name: egg
    also: [eggs]
    needs: [make an omelette, fry an egg, bake a cake, scrambled eggs]
    rooms: [kitchen]
  - name: faucet
    also: [tap]
    needs: [running water, fill a glass with water, rinse]
    rooms: [kitchen, bathroom]
  - name: footstool
    also: [foot rest, step stool]
    needs: [rest my feet, reach a high shelf]
    rooms: [living room, bedroom]
  - name: fork
    needs: [eat my dinner, eat pasta, eat salad]
    rooms: [kitchen, dining room]
  - name: garbage bag
    also: [trash bag, bin bag]
    needs: [take out the rubbish, line the bin, collect the garbage]
    rooms: [kitchen]
  - name: hand towel
    needs: [dry my hands, wipe my hands]
    rooms: [bathroom]
  - name: hand towel holder
    also: [hand towel ring]
    needs: [hang up the hand towel]
    rooms: [bathroom]
  - name: key chain
    also: [keys, car keys, house keys]
    needs: [unlock the door, drive the car, lock the house]
    rooms: [living room, bedroom, corridor]
  - name: knife
    also: [kitchen knife]
    needs: [cut the vegetables, slice bread, chop onions, cut meat]
    rooms: [kitchen]
  - name: ladle
    needs: [serve soup, scoop stew]
    rooms: [kitchen]
  - name: lettuce
    needs: [make a salad, fresh vegetables, a green salad]
    rooms: [kitchen]
  - name: light switch
    also: [switch]
    needs: [turn on the light, turn off the lights, the room is dark]
    rooms: [living room, bedroom, kitchen, bathroom, corridor]
  - name: newspaper
    also: [paper, magazine]
    needs: [read the news, do the crossword, catch up on current events]
    rooms: [living room]
  - name: ottoman
    also: [pouf]
    needs: [put my feet up, an extra seat]
    rooms: [living room]
  - name: painting
    also: [picture, art]
    needs: [look at some art, decorate the wall]
    rooms: [living room, bedroom]
  - name: pan
    also: [frying pan, skillet]
    needs: [fry something, cook pancakes, fry an egg, saute vegetables]
    rooms: [kitchen]
  - name: paper towel roll
    also: [paper towels, kitchen roll]
    needs: [wipe up a spill, clean up the mess, dry my hands]
    rooms: [kitchen]
  - name: pen
    also: [ballpoint]
    needs: [write something down, sign a document, write a note]
    rooms: [bedroom, living room, workstation]
  - name: pencil
    needs: [sketch a drawing, write a note, draw]
    rooms: [bedroom, living room]
  - name: pepper shaker
    also: [pepper]
    needs: [season the food, add pepper, spice up the dish]
    rooms: [kitchen]
  - name: pillow
    also: [cushion]
    needs: [rest my head, sleep comfortably, something soft to lean on]
    rooms: [bedroom, living room]
  - name: plate
    also: [dish]
    needs: [serve dinner, put food on, eat a meal]
    rooms: [kitchen, dining room]
  - name: plunger
    needs: [unclog the toilet, blocked drain, the toilet is blocked]
    rooms: [bathroom]
  - name: pot
    also: [saucepan, cooking pot]
    needs: [cook soup, boil pasta, boil water for cooking, make stew]
    rooms: [kitchen]
  - name: potato
    also: [potatoes]
    needs: [make mashed potatoes, make fries]
    rooms: [kitchen]
  - name: remote control
    also: [remote, tv remote]
    needs: [change the channel, turn on the tv, turn up the volume]
    rooms: [living room]
  - name: safe
    also: [strongbox]
    needs: [lock away valuables, keep money secure, store my passport safely]
    rooms: [bedroom, living room]
  - name: salt shaker
    also: [salt]
    needs: [season the food, add salt, the food is bland]
    rooms: [kitchen]
  - name: scrub brush
    also: [brush]
    needs: [scrub the bathtub, clean the toilet, scrub the tiles]
    rooms: [bathroom]
  - name: shower head
    also: [shower]
    needs: [take a shower, wash my hair, rinse off]
    rooms: [bathroom]
  - name: shower curtain
    needs: [privacy in the shower, keep the water in the shower]
    rooms: [bathroom]
  - name: side table
    also: [nightstand, end table, bedside table]
    needs: [put my glass down next to the bed, put my phone by the bed]
    rooms: [bedroom, living room]
  - name: soap bar
    also: [soap]
    needs: [wash my hands, wash with soap]
    rooms: [bathroom]
  - name: soap bottle
    also: [liquid soap, dish soap, hand soap]
    needs: [wash my hands, wash the dishes with soap]
    rooms: [kitchen, bathroom]
  - name: spatula
    also: [turner]
    needs: [flip the pancakes, flip a burger, stir fry]
    rooms: [kitchen]
  - name: spoon
    also: [teaspoon]
    needs: [eat soup, stir my coffee, eat cereal, eat yogurt]
    rooms: [kitchen, dining room]
  - name: spray bottle
    also: [cleaning spray, spray]
    needs: [clean the windows, spray the plants, disinfect the counter]
    rooms: [bathroom, kitchen]
  - name: statue
    also: [sculpture, figurine]
    needs: [decorate the shelf, look at a sculpture]
    rooms: [living room]
  - name: teddy bear
    also: [stuffed animal, cuddly toy, soft toy]
    needs: [something to cuddle, a toy for the child, comfort the baby]
    rooms: [bedroom]
  - name: tennis racket
    also: [racket, racquet, tennis racquet]
    needs: [play tennis, hit a tennis ball]
    rooms: [bedroom]
  - name: tissue box
    also: [tissues, kleenex]
    needs: [blow my nose, I have a cold, wipe my tears, sneezing]
    rooms: [bedroom, living room, bathroom]
  - name: toilet paper
    also: [toilet roll, loo roll]
    needs: [out of toilet paper, wipe after the toilet]
    rooms: [bathroom]
  - name: toilet paper hanger
    also: [toilet roll holder, toilet paper holder]
    needs: [put a new roll on, hang the toilet paper]
    rooms: [bathroom]
  - name: tomato
    also: [tomatoes]
    needs: [make a salad, make tomato sauce, fresh vegetables]
    rooms: [kitchen]
  - name: tv stand
    also: [media console]
    needs: [put the television on]
    rooms: [living room]
  - name: vase
    needs: [put the flowers in water, arrange flowers, display fresh flowers]
    rooms: [living room, kitchen]
  - name: watch
    also: [wristwatch]
    needs: [check the time, what time is it, time myself]
    rooms: [bedroom, living room]
  - name: watering can
    needs: [water the plants, water the flowers, the plants look thirsty]
    rooms: [living room, balcony]
  - name: wine bottle
    also: [wine]
    needs: [a glass of wine, open the wine, drink some wine]
    rooms: [kitchen, dining room]
  - name: coffee table
    needs: [put my drink down in the living room, put the magazines on the table]
    rooms: [living room, tea room]
  - name: ottoman bench
    also: [bench]
    needs: [sit at the end of the bed]
    rooms: [bedroom]
  - name: stool
    also: [bar stool]
    needs: [sit at the counter, a seat at the kitchen island]
    rooms: [kitchen]
  - name: cart
    also: [trolley]
    needs: [carry heavy things, move the boxes]
    rooms: [living room, storage room]
  - name: mug
    also: [coffee mug]
    needs: [drink hot coffee, a hot drink, drink tea]
    rooms: [kitchen, tea room]
