//Maya ASCII 2018 scene
//Name: group.ma
//Codeset: UTF-8
requires maya "2018";
currentUnit -l centimeter -a degree -t ntsc;
fileInfo "application" "sceneconv";
fileInfo "sceneconv.sourceScene" "crates.max";
fileInfo "sceneconv.sourceComment" "golden: a GROUP holding two objects";
createNode transform -n "Crates";
	addAttr -ci true -sn "aseName" -ln "aseName" -dt "string";
	setAttr ".aseName" -type "string" "Crates";
createNode transform -n "CrateA" -p "Crates";
	addAttr -ci true -sn "aseName" -ln "aseName" -dt "string";
	setAttr ".aseName" -type "string" "CrateA";
	setAttr ".t" -type "double3" -3 0 0;
createNode mesh -n "CrateAShape" -p "CrateA";
	setAttr -k off ".v";
	setAttr -s 3 ".vt[0:2]"
		-1 0 0
		1 0 0
		0 2 0;
	setAttr -s 3 ".ed[0:2]"
		0 1 0
		0 2 0
		1 2 0;
	setAttr -s 1 -ch 3 ".fc[0:0]" -type "polyFaces" 
		f 3 0 2 -2;
createNode transform -n "CrateB" -p "Crates";
	addAttr -ci true -sn "aseName" -ln "aseName" -dt "string";
	setAttr ".aseName" -type "string" "CrateB";
	setAttr ".t" -type "double3" 3 0 0;
	setAttr ".s" -type "double3" 2 2 2;
createNode mesh -n "CrateBShape" -p "CrateB";
	setAttr -k off ".v";
	setAttr -s 3 ".vt[0:2]"
		-1 0 0
		1 0 0
		0 2 0;
	setAttr -s 3 ".ed[0:2]"
		0 1 0
		0 2 0
		1 2 0;
	setAttr -s 1 -ch 3 ".fc[0:0]" -type "polyFaces" 
		f 3 0 2 -2;
select -ne :time1;
	setAttr ".o" 0;
createNode script -n "sceneConfigurationScriptNode";
	setAttr ".b" -type "string" "playbackOptions -min 0 -max 100 -ast 0 -aet 100 ";
	setAttr ".st" 6;
connectAttr "CrateAShape.iog" ":initialShadingGroup.dsm" -na;
connectAttr "CrateBShape.iog" ":initialShadingGroup.dsm" -na;
// End of group.ma
