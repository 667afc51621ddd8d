# A fixed-sentence answer set in the style of AHA's answers (our own wording): one sentence per
# failure type, no parameters. Load it with load_templates(".../terse_only.yaml") or point the
# generation config at it; the descriptive variant repeats the terse one.
name: terse_only
description: Fixed sentences, one per failure type, without distances, angles or object names.

success:
  terse: "Yes, the sub-task was completed."
  descriptive: "Yes, the sub-task was completed."

after_failure:
  terse: "No, a previous sub-task failed."
  descriptive: "No, a previous sub-task failed."

failures:
  grasp:
    terse: "No, the gripper failed to close on the object."
    descriptive: "No, the gripper failed to close on the object."
  slip:
    terse: "No, the object dropped out of the gripper."
    descriptive: "No, the object dropped out of the gripper."
  translation_x:
    terse: "No, the gripper missed its target position along the x axis."
    descriptive: "No, the gripper missed its target position along the x axis."
  translation_y:
    terse: "No, the gripper missed its target position along the y axis."
    descriptive: "No, the gripper missed its target position along the y axis."
  translation_z:
    terse: "No, the gripper missed its target position along the z axis."
    descriptive: "No, the gripper missed its target position along the z axis."
  rotation_x:
    terse: "No, the gripper ended up at a wrong roll orientation."
    descriptive: "No, the gripper ended up at a wrong roll orientation."
  rotation_y:
    terse: "No, the gripper ended up at a wrong pitch orientation."
    descriptive: "No, the gripper ended up at a wrong pitch orientation."
  rotation_z:
    terse: "No, the gripper ended up at a wrong yaw orientation."
    descriptive: "No, the gripper ended up at a wrong yaw orientation."
  no_rotation:
    terse: "No, the gripper failed to change its orientation."
    descriptive: "No, the gripper failed to change its orientation."
  wrong_sequence:
    terse: "No, the steps were carried out in the wrong order."
    descriptive: "No, the steps were carried out in the wrong order."
  wrong_object:
    terse: "No, the robot acted on the wrong object."
    descriptive: "No, the robot acted on the wrong object."
