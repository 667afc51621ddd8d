# FailAtlas default answer templates (our own wording).
#
# Every answer starts with its label word followed by a comma ("No, ..." / "Yes, ..."), because
# AHA-style evaluation reads the label as the word before the first comma.
# Placeholders are {name} fields; the names each key may use are listed in
# failgen_core/qa/templates.py (PLACEHOLDERS). Sub-task texts are imperative clauses
# ("pick up the red block"), so they read well after "failed to" / "could not".
#
# A descriptive answer may be a list of paraphrases with the same placeholders; the episode's seed
# picks one per answer. Every clause is either a measured slot ({outcome}, {distance}, {angle}, ...)
# or true of every rollout the type keeps. "commanded" answers are used when the realised offset does
# not show the perturbation (under 1 cm, or another axis moved more); "cause" names the perturbation
# when the failure shows at a later sub-task (the earlier_cause answers).
name: default
description: >-
  Terse answers name the failure in one short sentence; descriptive answers say what the frames
  of the asked sub-task show, with measured quantities (the realised offset or angle, what the gripper
  held, where objects ended), and name an earlier sub-task when the cause lies there.

success:
  terse: "Yes, it succeeded."
  descriptive:
    - "Yes, the robot managed to {subtask_text}."
    - "Yes, the frames show that the robot was able to {subtask_text}."
    - "Yes, this sub-task worked: the robot managed to {subtask_text} as asked."
    - "Yes, the robot was able to {subtask_text}, as the frames show."

after_failure:
  terse: "No, an earlier sub-task had already failed."
  descriptive:
    - "No, the robot could not {subtask_text} because it had already failed to {failed_subtask_text}."
    - "No, it had already failed to {failed_subtask_text}, so it could not {subtask_text}."
    - "No, once it had failed to {failed_subtask_text}, the robot was unable to {subtask_text}."

earlier_cause:
  descriptive:
    - "No, {outcome}. The cause came earlier, when the robot was to {cause_subtask_text}: {cause}. So it failed to {subtask_text}."
    - "No, it failed to {subtask_text}: {outcome}, because when the robot was to {cause_subtask_text}, {cause}."
    - "No, {outcome}; this goes back to the sub-task \"{cause_subtask_text}\", where {cause}, so the robot failed to {subtask_text}."
    - "No, the robot could not {subtask_text}: {outcome}. That goes back to an earlier sub-task, \"{cause_subtask_text}\", in which {cause}."
    - "No, {outcome}, so the robot could not {subtask_text}; the cause was at the earlier sub-task \"{cause_subtask_text}\", where {cause}."

observed:
  descriptive:
    - "No, {outcome}, so the robot failed to {subtask_text}."
    - "No, the robot failed to {subtask_text}: {outcome}."
    - "No, the robot could not {subtask_text}: {outcome}."
    - "No, the frames show that {outcome}, so the robot could not {subtask_text}."

failures:
  grasp:
    terse: "No, the gripper never closed on the {object}."
    descriptive:
      - "No, the gripper reached the {object} but never closed its fingers, so it failed to {subtask_text}."
      - "No, the fingers never closed on the {object}, so the robot failed to {subtask_text}."
      - "No, the robot failed to {subtask_text}: the gripper came to the {object} but its fingers never closed."
      - "No, the gripper got to the {object}, yet its fingers never closed, so the robot could not {subtask_text}."
      - "No, the robot could not {subtask_text}: when the gripper reached the {object}, its fingers never closed."
    cause: "the gripper never closed its fingers on the {object}"
  slip:
    terse: "No, the {object} slipped out of the gripper."
    descriptive:
      - "No, the gripper let go of the {object} {fail_after_steps} into the motion: {outcome}, so the robot failed to {subtask_text}."
      - "No, {fail_after_steps} into the motion the gripper let go of the {object}: {outcome}, so it failed to {subtask_text}."
      - "No, the robot failed to {subtask_text}: the gripper let go of the {object} {fail_after_steps} into the motion and {outcome}."
      - "No, the gripper lost its hold on the {object} {fail_after_steps} into the motion: {outcome}, so the robot could not {subtask_text}."
      - "No, the robot could not {subtask_text}: {fail_after_steps} into the motion the gripper let go of the {object}, and {outcome}."
    cause: "the gripper let go of the {object} {fail_after_steps} into the motion"
  translation_x:
    terse: "No, the gripper's target was shifted {distance} along the x axis."
    descriptive:
      - "No, the gripper ended up {distance} {direction} of where it should have been: {outcome}, so it failed to {subtask_text}."
      - "No, the gripper stopped {distance} {direction} of its proper position along x: {outcome}, so the robot failed to {subtask_text}."
      - "No, the robot failed to {subtask_text}: the gripper was {distance} {direction} of where it should have been, and {outcome}."
      - "No, the robot could not {subtask_text}: the gripper came to rest {distance} {direction} of its target along x, and {outcome}."
      - "No, {outcome}: the gripper was {distance} {direction} of where it should have been along x, so the robot could not {subtask_text}."
    commanded:
      - "No, the gripper's target was shifted {distance} {direction} along x, and {outcome}, so it failed to {subtask_text}."
      - "No, the robot aimed {distance} {direction} of the right spot along x: {outcome}, so it failed to {subtask_text}."
      - "No, the gripper was sent {distance} {direction} of the right spot along x; {outcome}, so the robot could not {subtask_text}."
    cause: "the gripper ended up {distance} {direction} of where it should have been"
  translation_y:
    terse: "No, the gripper's target was shifted {distance} along the y axis."
    descriptive:
      - "No, the gripper ended up {distance} {direction} of where it should have been next to the {object}: {outcome}, so it failed to {subtask_text}."
      - "No, the gripper stopped {distance} {direction} of its proper position: {outcome}, so the robot failed to {subtask_text}."
      - "No, the robot failed to {subtask_text}: the gripper was {distance} {direction} of where it should have been, and {outcome}."
      - "No, the robot could not {subtask_text}: the gripper came to rest {distance} {direction} of its target, and {outcome}."
      - "No, {outcome}: the gripper was {distance} {direction} of where it should have been, so the robot could not {subtask_text}."
    commanded:
      - "No, the gripper's target was shifted {distance} {direction}, and {outcome}, so it failed to {subtask_text}."
      - "No, the robot aimed {distance} {direction} of the right spot: {outcome}, so it failed to {subtask_text}."
      - "No, the gripper was sent {distance} {direction} of the right spot; {outcome}, so the robot could not {subtask_text}."
    cause: "the gripper ended up {distance} {direction} of where it should have been"
  translation_z:
    terse: "No, the gripper's target was shifted {distance} along the z axis."
    descriptive:
      - "No, the gripper went {distance} too far {direction}, to the wrong height: {outcome}, so it failed to {subtask_text}."
      - "No, the gripper ended {distance} too far {direction}, at the wrong height: {outcome}, so the robot failed to {subtask_text}."
      - "No, the robot failed to {subtask_text}: the gripper was at the wrong height, {distance} too far {direction}, and {outcome}."
      - "No, the robot could not {subtask_text}: the gripper came to rest {distance} too far {direction}, at the wrong height, and {outcome}."
      - "No, {outcome}: the gripper was at the wrong height, {distance} too far {direction}, so the robot could not {subtask_text}."
    commanded:
      - "No, the gripper's target was moved {distance} {direction}, and {outcome}, so it failed to {subtask_text}."
      - "No, the robot aimed for the wrong height ({distance} {direction}): {outcome}, so it failed to {subtask_text}."
      - "No, the gripper was sent to the wrong height, {distance} {direction}; {outcome}, so the robot could not {subtask_text}."
    cause: "the gripper went {distance} too far {direction}, to the wrong height"
  rotation_x:
    terse: "No, the gripper's roll was off by {angle}."
    descriptive:
      - "No, the gripper was rolled {angle} {rotation_direction} from the right orientation: {outcome}, so it failed to {subtask_text}."
      - "No, the gripper's roll was {angle} {rotation_direction} off: {outcome}, so the robot failed to {subtask_text}."
      - "No, the robot failed to {subtask_text}: the gripper was rolled {angle} {rotation_direction}, and {outcome}."
      - "No, the robot could not {subtask_text}: its gripper sat at a roll {angle} {rotation_direction} off the right orientation, and {outcome}."
      - "No, {outcome}: the gripper was rolled {angle} {rotation_direction} from the right orientation, so the robot could not {subtask_text}."
    cause: "the gripper was rolled {angle} {rotation_direction}"
  rotation_y:
    terse: "No, the gripper's pitch was off by {angle}."
    descriptive:
      - "No, the gripper was pitched {angle} {rotation_direction}: {outcome}, so it failed to {subtask_text}."
      - "No, the gripper's pitch was {angle} {rotation_direction} off: {outcome}, so the robot failed to {subtask_text}."
      - "No, the robot failed to {subtask_text}: the gripper was pitched {angle} {rotation_direction}, and {outcome}."
      - "No, the robot could not {subtask_text}: its gripper sat at a pitch {angle} {rotation_direction} off the right orientation, and {outcome}."
      - "No, {outcome}: the gripper was pitched {angle} {rotation_direction}, so the robot could not {subtask_text}."
    cause: "the gripper was pitched {angle} {rotation_direction}"
  rotation_z:
    terse: "No, the gripper's yaw was off by {angle}."
    descriptive:
      - "No, the gripper was turned {angle} {rotation_direction} about the vertical axis: {outcome}, so it failed to {subtask_text}."
      - "No, the gripper's yaw was {angle} {rotation_direction} off: {outcome}, so the robot failed to {subtask_text}."
      - "No, the robot failed to {subtask_text}: the gripper was yawed {angle} {rotation_direction}, and {outcome}."
      - "No, the robot could not {subtask_text}: its gripper sat at a yaw {angle} {rotation_direction} off the right orientation, and {outcome}."
      - "No, {outcome}: the gripper was yawed {angle} {rotation_direction} about the vertical axis, so the robot could not {subtask_text}."
    cause: "the gripper was yawed {angle} {rotation_direction} about the vertical axis"
  no_rotation:
    terse: "No, the gripper did not turn to the new orientation."
    descriptive:
      - "No, the gripper kept the orientation it had for the step \"{previous_subtask}\" instead of turning: {outcome}, so it failed to {subtask_text}."
      - "No, the gripper did not rotate and kept its orientation from \"{previous_subtask}\": {outcome}, so the robot failed to {subtask_text}."
      - "No, the robot failed to {subtask_text}: the gripper kept the orientation of \"{previous_subtask}\" instead of turning, and {outcome}."
      - "No, the robot could not {subtask_text}: the gripper never turned from the orientation of \"{previous_subtask}\", and {outcome}."
      - "No, {outcome}: the gripper did not turn and still had its orientation from \"{previous_subtask}\", so the robot could not {subtask_text}."
    cause: "the gripper kept the orientation it had for \"{previous_subtask}\" instead of turning"
  wrong_sequence:
    terse: "No, the robot did the steps in the wrong order."
    descriptive:
      - "No, the robot tried to \"{second_subtask}\" before it had done \"{first_subtask}\": {outcome}, so it failed to {subtask_text}."
      - "No, the steps were done in the wrong order, \"{second_subtask}\" before \"{first_subtask}\": {outcome}, so the robot failed to {subtask_text}."
      - "No, the robot failed to {subtask_text}: it did \"{second_subtask}\" before it had done \"{first_subtask}\", and {outcome}."
      - "No, the robot could not {subtask_text}: the steps came out of order, \"{second_subtask}\" done before \"{first_subtask}\", and {outcome}."
      - "No, {outcome}: the robot did \"{second_subtask}\" before \"{first_subtask}\", in the wrong order, so it could not {subtask_text}."
    cause: "the robot did \"{second_subtask}\" before it had done \"{first_subtask}\""
  wrong_object:
    terse: "No, the robot handled the wrong object."
    descriptive:
      - "No, the robot went for the {alternative} instead of the {original}: {outcome}, so it failed to {subtask_text}."
      - "No, the robot handled the {alternative} instead of the {original}: {outcome}, so it failed to {subtask_text}."
      - "No, the robot failed to {subtask_text}: it went for the {alternative} instead of the {original}, and {outcome}."
      - "No, the robot could not {subtask_text}, because it went for the {alternative} instead of the {original}: {outcome}."
      - "No, {outcome}: the robot went for the {alternative} instead of the {original}, so it could not {subtask_text}."
    cause: "the robot went for the {alternative} instead of the {original}"
