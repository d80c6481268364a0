#pragma once
// Undo and redo for the workspace's edits. A command holds a compact before/after patch of what
// it changed (engine/edit: never a snapshot of a whole image or mesh) and can redo and undo it.
// Consecutive commands of one continuous action (the segments of one brush stroke) merge into
// one step. The stack keeps at most `max_bytes` of patches, dropping the oldest steps first,
// and tracks whether the state is the one last saved (clean) or not (dirty).

#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace semap::ui {

class Command {
 public:
  virtual ~Command() = default;
  /// Shown in the Edit menu: "Undo brush".
  virtual std::string name() const = 0;
  virtual void Redo() = 0;
  virtual void Undo() = 0;
  /// Memory held by the command's patches, bytes.
  virtual std::size_t bytes() const = 0;
  /// Absorbs `next`, which was done just after this command, when both are parts of one
  /// action (same non-zero merge_key() and kind); returns whether it did. `next` has already
  /// been applied.
  virtual bool MergeWith(Command& next) {
    (void)next;
    return false;
  }
  /// Commands with the same non-zero key are parts of one action (e.g. a stroke's id).
  virtual std::uint64_t merge_key() const { return 0; }
};

class CommandStack {
 public:
  static constexpr std::size_t kDefaultMaxBytes = std::size_t{256} << 20;

  explicit CommandStack(std::size_t max_bytes = kDefaultMaxBytes) : max_bytes_(max_bytes) {}

  /// Applies `command` (Redo) and records it as the newest step, discarding the steps that
  /// were undone; merges it into the newest step when that accepts it. Then drops the oldest
  /// steps while more than max_bytes are held (the newest step always stays).
  void Push(std::unique_ptr<Command> command);
  bool CanUndo() const { return position_ > 0; }
  bool CanRedo() const { return position_ < steps_.size(); }
  void Undo();
  void Redo();
  /// Names of the step Undo() / Redo() would take ("" when none).
  std::string UndoName() const;
  std::string RedoName() const;

  /// Steps that can be undone, and redone.
  std::size_t undo_count() const { return position_; }
  std::size_t redo_count() const { return steps_.size() - position_; }
  /// Steps dropped to respect max_bytes since construction or Clear().
  std::size_t dropped() const { return dropped_; }
  std::size_t bytes() const { return bytes_; }
  std::size_t max_bytes() const { return max_bytes_; }

  /// The current state is the saved one.
  void SetClean();
  /// Whether the state is the one last marked clean (false once that state can no longer be
  /// reached by undo or redo).
  bool IsClean() const { return clean_ == position_; }
  /// Forgets every step; the current state becomes clean.
  void Clear();

  /// Called after every change of the stack (push, undo, redo, clean state).
  std::function<void()> on_changed;

 private:
  void Changed() const {
    if (on_changed) on_changed();
  }

  std::deque<std::unique_ptr<Command>> steps_;
  std::size_t position_ = 0;  ///< steps_[0, position_) are done
  std::optional<std::size_t> clean_ = 0;
  std::size_t bytes_ = 0;
  std::size_t max_bytes_;
  std::size_t dropped_ = 0;
};

}  // namespace semap::ui
