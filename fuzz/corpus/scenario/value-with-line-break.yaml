estimator: {kind: "e\nkf\t"}
controller: {kind: "an\npc"}
