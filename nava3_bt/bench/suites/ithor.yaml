# Tasks in four human-designed AI2-THOR rooms (a kitchen, a living room, a bedroom and a
# bathroom from the procthor wheel's metadata), six each; one instance fulfils each.
name: ithor
description: 24 tasks over four real AI2-THOR rooms
tasks:
  - {id: k1-01, world: "ithor:FloorPlan1", goal: "CoffeeMachine|-01.98|+00.90|-00.19", instruction: Make me a coffee please}
  - {id: k1-02, world: "ithor:FloorPlan1", goal: "Microwave|-00.24|+01.69|-02.53", instruction: My lunch needs warming up}
  - {id: k1-03, world: "ithor:FloorPlan1", goal: "Toaster|-01.84|+00.90|+00.13", instruction: I want some toast for breakfast}
  - {id: k1-04, world: "ithor:FloorPlan1", goal: "Fridge|-02.10|+00.00|+01.07", instruction: I want a cold drink}
  - {id: k1-05, world: "ithor:FloorPlan1", goal: "Kettle|+01.04|+00.90|-02.60", instruction: I want hot water for a pot of tea}
  - {id: k1-06, world: "ithor:FloorPlan1", goal: "GarbageCan|-01.94|00.00|+02.03", instruction: I have rubbish to get rid of}
  - {id: l201-01, world: "ithor:FloorPlan201", goal: "Television|-02.36|+01.21|+06.24", instruction: I want to see the evening news on TV}
  - {id: l201-02, world: "ithor:FloorPlan201", goal: "RemoteControl|-02.58|+00.74|-00.15", instruction: "I'd like to switch to another channel"}
  - {id: l201-03, world: "ithor:FloorPlan201", goal: "Newspaper|-02.76|+00.68|+01.18", instruction: "I'd like to read today's paper"}
  - {id: l201-04, world: "ithor:FloorPlan201", goal: "Sofa|-02.40|00.00|+03.42", instruction: I want to stretch out and rest}
  - {id: l201-05, world: "ithor:FloorPlan201", goal: "HousePlant|-02.93|+00.60|-00.09", instruction: The plant needs watering}
  - {id: l201-06, world: "ithor:FloorPlan201", goal: "Laptop|-01.70|+00.68|+01.66", instruction: I need to read my emails}
  - {id: b301-01, world: "ithor:FloorPlan301", goal: "Bed|-00.64|+00.01|+00.87", instruction: "I'd like a nap"}
  - {id: b301-02, world: "ithor:FloorPlan301", goal: "AlarmClock|-01.28|+01.24|-00.47", instruction: I must wake up early tomorrow morning}
  - {id: b301-03, world: "ithor:FloorPlan301", goal: "CellPhone|-00.26|+00.56|+00.52", instruction: I want to call my mom}
  - {id: b301-04, world: "ithor:FloorPlan301", goal: "BasketBall|+00.24|+00.13|-01.24", instruction: I want to play some basketball}
  - {id: b301-05, world: "ithor:FloorPlan301", goal: "Mirror|+01.99|+01.38|+01.88", instruction: I want to check my hair}
  - {id: b301-06, world: "ithor:FloorPlan301", goal: "Boots|-01.28|+00.01|-01.34", instruction: "It's raining, I need my boots"}
  - {id: ba401-01, world: "ithor:FloorPlan401", goal: "Bathtub|-00.21|+00.36|+00.92", instruction: "I'd like a long soak in the tub"}
  - {id: ba401-02, world: "ithor:FloorPlan401", goal: "Toilet|+00.06|+00.00|+03.10", instruction: I need to use the toilet}
  - {id: ba401-03, world: "ithor:FloorPlan401", goal: "HandTowel|-03.42|+01.34|+02.10", instruction: "My hands are wet, I need to dry them"}
  - {id: ba401-04, world: "ithor:FloorPlan401", goal: "GarbageCan|+00.05|00.00|+03.88", instruction: I need to throw away this tissue}
  - {id: ba401-05, world: "ithor:FloorPlan401", goal: "Sink|-03.12|-00.01|+01.53", instruction: I want to wash my face}
  - {id: ba401-06, world: "ithor:FloorPlan401", goal: "Candle|-03.11|+00.23|-00.05", instruction: I want some candlelight}
